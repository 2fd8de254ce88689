/// @file
/// The frontier explorer (see explorer.hpp; the reasoning is at the end of this file).
#include "hm/bridge/mapping/explorer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace hm::mapping {

namespace {

constexpr int32_t kSweepPlans = 3;  // a 120 deg turn takes well under one plan period
constexpr int32_t kBackOffPlans = 8;
constexpr double kHeadingTol = 0.35;  // 20 deg: facing a target / a sweep finished

std::string fmt_m(double m) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f m", m);
  return buf;
}

}  // namespace

FrontierExplorer::FrontierExplorer(const FrontierExplorerConfig& cfg) : cfg_(cfg) {}

std::size_t FrontierExplorer::unreachable_count() const {
  std::size_t n = 0;
  for (const FrontierReport& f : summary_.frontiers) {
    n += (f.state == FrontierState::NoViewpoint || f.state == FrontierState::Blocked ||
          f.state == FrontierState::GivenUp)
             ? 1
             : 0;
  }
  return n;
}

void FrontierExplorer::prepare(GlobalMap& map, const Pose2& pose) {
  if (!search_) {
    res_m_ = map.resolution_m();
    ViewpointParams vp;
    const double range_m =
        std::min(cfg_.view_range_m, map.config().sonar.free_limit_m - cfg_.min_clear_beyond_m);
    vp.view_range_cells = std::max(1.0, range_m / res_m_);
    vp.min_view_cells = cfg_.min_view_m / res_m_;
    vp.shrink = cfg_.shrink;
    vp.sample_spacing_cells = std::max(1.0, 0.25 / res_m_);
    vp.min_frontier_cells = cfg_.min_frontier_cells;
    vp.min_depth_cells = std::max(1, static_cast<int32_t>(std::lround(cfg_.min_depth_m / res_m_)));
    vp.size_weight = cfg_.size_weight;
    vp.size_bonus_cap_m = cfg_.size_bonus_cap_m;
    vp.turn_cost_m_per_rad = cfg_.turn_cost_m_per_rad;
    vp.hysteresis_m = cfg_.hysteresis_m;
    vp.max_tries = cfg_.max_tries;
    search_ = std::make_unique<ViewpointSearch>(vp);
    watch_ =
        ProgressWatch(std::max<int64_t>(1, std::llround(cfg_.min_gain_m2 / (res_m_ * res_m_))));
    // Looks are recorded as far as the sonar changes the map (its no-echo free limit).
    const int32_t r =
        std::max(1, static_cast<int32_t>(std::ceil(map.config().sonar.free_limit_m / res_m_)));
    look_fan_ = RayFan(r, std::max(16, static_cast<int32_t>(std::ceil(6.2832 * r))));
  }
  // The robot stands on free space: clear its footprint (sonars never see under the robot).
  const Cell robot = map.cell_of(pose.x_m, pose.y_m);
  const int32_t rr = static_cast<int32_t>(std::ceil(cfg_.robot_radius_m / res_m_));
  for (int32_t dy = -rr; dy <= rr; ++dy) {
    for (int32_t dx = -rr; dx <= rr; ++dx) {
      const Cell c{robot.x + dx, robot.y + dy};
      const Point2 p = map.centre_of(c);
      if (geo::distance_m(pose, p) <= cfg_.robot_radius_m &&
          map.cell_class(c) != CellClass::Occupied) {
        map.add_logodds(c, map.config().logodds_min - map.logodds(c));
      }
    }
  }
  view_ = map.class_view();
  bool overflowed = false;
  const std::vector<Cell> changes = map.take_class_changes(&overflowed);
  if (overflowed || map.geometry_version() != geometry_version_) {
    tracker_.rebuild(view_);
    geometry_version_ = map.geometry_version();
  } else {
    tracker_.update(view_, changes);
  }
  frontiers_ = tracker_.frontiers();
  mem_.looked.align(view_);
  mem_.tries.align(view_);
  mem_.approached.align(view_);
  ever_known_.align(view_);
  const size_t n = size_t(view_.width) * size_t(view_.height);
  for (size_t i = 0; i < n; ++i) {
    if (view_.cells[i] != static_cast<uint8_t>(CellClass::Unknown) &&
        ever_known_.at(int64_t(i)) == 0) {
      ever_known_.at(int64_t(i)) = 1;
      ++known_cells_;
    }
  }
  // Obstacles: the log-odds layer's Occupied cells plus the cells the firmware's own HIMM layer
  // holds as hit (its obstacle avoidance steers by that layer, so the robot will not go there).
  obstacles_.assign(view_.cells, view_.cells + n);
  Cell lo;
  Cell hi;
  if (cfg_.himm_obstacle_count > 0 && map.observed_bounds(lo, hi)) {
    const int32_t y0 = std::max(0, lo.y - view_.origin_y);
    const int32_t y1 = std::min(view_.height - 1, hi.y - view_.origin_y);
    const int32_t x0 = std::max(0, lo.x - view_.origin_x);
    const int32_t x1 = std::min(view_.width - 1, hi.x - view_.origin_x);
    for (int32_t y = y0; y <= y1; ++y) {
      for (int32_t x = x0; x <= x1; ++x) {
        const uint8_t code = map.count_code(Cell{view_.origin_x + x, view_.origin_y + y});
        if (code > cfg_.himm_obstacle_count) {  // code = count + 1
          obstacles_[size_t(int64_t(y) * view_.width + x)] =
              static_cast<uint8_t>(CellClass::Occupied);
        }
      }
    }
  }
  obst_view_ = view_;
  obst_view_.cells = obstacles_.data();
  clearance_field(obst_view_, clearance_);
  sight_.reset(obst_view_, cfg_.sight_gap_m / res_m_,
               static_cast<int32_t>(std::floor(cfg_.sight_unknown_m / res_m_ + 1e-9)));
  mark_looked(sight_, look_fan_, robot, pose.theta_rad, cfg_.ring,
              static_cast<int32_t>(std::lround(cfg_.look_unknown_m / res_m_)), mem_.looked);
}

int32_t FrontierExplorer::frontier_at(Cell c) const {
  int32_t best = -1;
  int32_t best_d = 3;  // a frontier cell within two cells still names the same frontier
  for (size_t f = 0; f < frontiers_.size(); ++f) {
    for (const Cell& q : frontiers_[f].cells) {
      const int32_t d = std::max(std::abs(q.x - c.x), std::abs(q.y - c.y));
      if (d < best_d) {
        best_d = d;
        best = int32_t(f);
        if (d == 0) return best;
      }
    }
  }
  return best;
}

void FrontierExplorer::mark_approached(Cell at, double radius_m) {
  // Frontiers whose nearest reachable place is this close to where the robot went were looked at
  // from there too.
  const int32_t r = static_cast<int32_t>(std::ceil(radius_m / res_m_));
  for (int32_t dy = -r; dy <= r; ++dy) {
    for (int32_t dx = -r; dx <= r; ++dx) {
      const Cell c{at.x + dx, at.y + dy};
      if (dx * dx + dy * dy <= r * r && view_.contains(c))
        mem_.approached.at(view_.index_of(c)) = 1;
    }
  }
}

int64_t FrontierExplorer::goal_id(const ViewGoal& g) {
  // The same goal while its frontier holds the cell an earlier goal looked at; the last few goals
  // are remembered so that coming back to one keeps its id.
  for (auto it = recent_goals_.rbegin(); it != recent_goals_.rend(); ++it) {
    if (it->approach == g.approach && frontier_at(it->target) == g.frontier) {
      it->target = g.target;
      return it->id;
    }
  }
  if (recent_goals_.size() >= 8) recent_goals_.erase(recent_goals_.begin());
  recent_goals_.push_back(RecentGoal{++goal_ids_, g.target, g.approach});
  return goal_ids_;
}

double FrontierExplorer::distance_cells(Cell robot, int32_t f) const {
  double best = 1e9;
  for (const Cell& c : frontiers_[size_t(f)].cells) {
    best = std::min(best, std::hypot(double(c.x - robot.x), double(c.y - robot.y)));
  }
  return best;
}

KeepGoal FrontierExplorer::keep_goal() const {
  KeepGoal k;
  if (!has_goal_ || goal_approach_) {
    return k;
  }
  k.frontier = frontier_at(goal_target_);
  k.target = goal_target_;
  k.viewpoint = view_.contains(goal_viewpoint_) ? view_.index_of(goal_viewpoint_) : -1;
  return k;
}

void FrontierExplorer::note_arrival(const Pose2& pose) {
  if (!has_goal_ || geo::distance_m(pose, map_centre(goal_viewpoint_)) >
                        (goal_approach_ ? cfg_.arrive_approach_m : cfg_.arrive_m)) {
    arrived_plans_ = 0;
    return;
  }
  ++arrived_plans_;
  const bool facing = std::abs(geo::wrap_rad(pose.theta_rad - goal_heading_rad_)) <= kHeadingTol;
  if (!facing && arrived_plans_ < 3) {
    return;  // let the firmware finish its turn towards the target
  }
  if (goal_approach_) {
    mark_approached(goal_viewpoint_, cfg_.approach_radius_m);
    approach_done_ = true;
  } else if (view_.contains(goal_target_)) {
    // Looked at from here, whatever the rays from the robot's cell say.
    const double d = std::hypot(double(goal_target_.x - goal_viewpoint_.x),
                                double(goal_target_.y - goal_viewpoint_.y));
    uint8_t& l = mem_.looked.at(view_.index_of(goal_target_));
    l = std::min(l, static_cast<uint8_t>(std::min(254.0, std::round(d))));
  }
  has_goal_ = false;
  arrived_plans_ = 0;
}

ViewGoal FrontierExplorer::plan(Cell robot, const Pose2& pose) {
  const double radius_cells = cfg_.robot_radius_m / res_m_;
  std::vector<double> margins;
  if (wide_left_ > 0) {
    --wide_left_;
    margins.push_back(cfg_.wide_margin_cells);
  }
  margins.push_back(cfg_.margin_cells);
  if (cfg_.narrow_margin_cells < cfg_.margin_cells) margins.push_back(cfg_.narrow_margin_cells);
  const KeepGoal keep = keep_goal();
  ViewGoal g;
  for (size_t m = 0; m < margins.size(); ++m) {
    CostParams cp;
    cp.blocked_radius_cells = radius_cells + margins[m];
    cp.soft_radius_cells = cp.blocked_radius_cells + cfg_.soft_band_m / res_m_;
    cp.soft_penalty = cfg_.soft_penalty;
    make_cost_grid(obst_view_, clearance_, cp, cost_);
    carve_escape(obst_view_, robot, static_cast<int32_t>(std::ceil(0.4 / res_m_)), cost_);
    g = search_->evaluate(frontiers_, sight_, cost_, mem_, robot, pose.theta_rad, res_m_, keep);
    if (g.valid) {
      summary_.wide_plans += margins[m] > cfg_.margin_cells ? 1u : 0u;
      summary_.narrow_plans += margins[m] < cfg_.margin_cells ? 1u : 0u;
      fruitless_approaches_ = 0;  // a viewpoint again: the approaches, if any, were worth it
      approach_done_ = false;
      return g;
    }
  }
  // No frontier has a reachable useful viewpoint: the nearest place to one not approached yet
  // (the current approach is kept while it is still one), until too many in a row found nothing.
  if (approach_done_) {
    approach_done_ = false;
    ++fruitless_approaches_;
  }
  if (fruitless_approaches_ >= cfg_.max_fruitless_approaches) {
    return ViewGoal{};
  }
  const int32_t keep_f = has_goal_ && goal_approach_ ? frontier_at(goal_target_) : -1;
  g = search_->approach(cost_, mem_, res_m_, keep_f, p_hysteresis_cells());
  if (g.valid && g.frontier != keep_f) {
    ++summary_.approaches;
  }
  return g;
}

bool FrontierExplorer::escalate(const ViewGoal& g, const Pose2& pose) {
  watch_.restart();
  if (level_ == 0) {
    level_ = 1;
    recovery_.start_sweep(pose, cfg_.sweep_turn_rad, kSweepPlans);
    ++summary_.sweeps;
    return true;
  }
  Point2 back;
  if (level_ == 1 && trail_.back_point(Point2{pose.x_m, pose.y_m}, cfg_.back_off_m, back)) {
    level_ = 2;
    recovery_.start_back_off(back, kBackOffPlans);
    wide_left_ = cfg_.wide_plans;
    ++summary_.back_offs;
    return true;
  }
  // Give the goal up: its frontier's cells count one more failed try.
  level_ = 0;
  has_goal_ = false;
  ++summary_.goals_given_up;
  if (g.frontier >= 0 && size_t(g.frontier) < frontiers_.size()) {
    for (const Cell& c : frontiers_[size_t(g.frontier)].cells) {
      uint8_t& t = mem_.tries.at(view_.index_of(c));
      t = static_cast<uint8_t>(std::min(254, t + 1));
    }
  }
  if (g.approach) {
    mark_approached(g.viewpoint_cell, cfg_.approach_radius_m);
    approach_done_ = true;
  }
  return false;
}

ExploreStep FrontierExplorer::step(GlobalMap& map, const Pose2& pose) {
  prepare(map, pose);
  ++summary_.plans;
  const Cell robot = map.cell_of(pose.x_m, pose.y_m);
  note_arrival(pose);
  trail_.push(Point2{pose.x_m, pose.y_m});
  mark_approached(robot, cfg_.passed_radius_m);
  RecoveryCommand rc;
  if (recovery_.step(pose, cfg_.reach_m, kHeadingTol, rc)) {
    return recovery_step(rc);
  }
  for (int attempt = 0; attempt < 2; ++attempt) {
    const ViewGoal g = plan(robot, pose);
    summarise();
    if (!g.valid) {
      has_goal_ = false;
      // A final sweep that made new space known was not a last look: the map around the robot
      // was still filling in (sparse cones at the start, scans lost on a noisy link), so plan
      // again after one more sweep instead of declaring done.
      if (final_sweeps_done_ > 0 && known_cells_ - final_sweep_known_ >= watch_.min_gain_cells()) {
        final_sweeps_done_ = 0;
      }
      if (final_sweeps_done_ < cfg_.final_sweeps) {
        ++final_sweeps_done_;
        final_sweep_known_ = known_cells_;
        ++summary_.sweeps;
        recovery_.start_sweep(pose, cfg_.sweep_turn_rad, kSweepPlans);
        if (recovery_.step(pose, cfg_.reach_m, kHeadingTol, rc)) return recovery_step(rc);
      }
      return done_step();
    }
    final_sweeps_done_ = 0;
    const int32_t idle = watch_.update(known_cells_, goal_id(g), g.path_m / res_m_,
                                       distance_cells(robot, g.frontier));
    if (idle == 0) {
      level_ = 0;
    }
    if (idle < cfg_.stall_plans) {
      return goal_step(g, pose);
    }
    if (escalate(g, pose) && recovery_.step(pose, cfg_.reach_m, kHeadingTol, rc)) {
      return recovery_step(rc);
    }
    // Given up (or the recovery ended at once): plan again without it.
  }
  return done_step();
}

ExploreStep FrontierExplorer::goal_step(const ViewGoal& g, const Pose2& pose) {
  const std::vector<Cell> path = search_->field().path_to(g.viewpoint);
  const std::vector<Cell> wps = simplify_costed(cost_, path, cfg_.max_waypoints);
  ExploreStep s;
  for (const Cell& c : wps) {
    s.waypoints.push_back(map_centre(c));
  }
  if (s.waypoints.empty()) {
    s.waypoints.push_back(map_centre(g.viewpoint_cell));
  }
  s.waypoint = s.waypoints.front();
  const Point2 v = map_centre(g.viewpoint_cell);
  const Point2 t = map_centre(g.target);
  if (g.target != g.viewpoint_cell) {
    // Turn on arrival only as far as needed to put the nearest sonar axis on the target (at most
    // half the sonar spacing): a full turn to face it with the front sonar costs time and, on the
    // thesis robot, heading error.
    const Point2 from =
        s.waypoints.size() >= 2 ? s.waypoints[s.waypoints.size() - 2] : Point2{pose.x_m, pose.y_m};
    const double arrive = geo::distance_m(from, v) > 0.1
                              ? std::atan2(v.y_m - from.y_m, v.x_m - from.x_m)
                              : pose.theta_rad;
    const double spacing = cfg_.ring.count > 0 ? cfg_.ring.spacing_rad : 6.283185307179586;
    const double rel = geo::wrap_rad(std::atan2(t.y_m - v.y_m, t.x_m - v.x_m) - arrive);
    s.has_final_heading = true;
    s.final_heading_rad = geo::wrap_rad(arrive + rel - std::round(rel / spacing) * spacing);
  }
  has_goal_ = true;
  goal_approach_ = g.approach;
  goal_target_ = g.target;
  goal_viewpoint_ = g.viewpoint_cell;
  goal_heading_rad_ = s.has_final_heading ? s.final_heading_rad : pose.theta_rad;
  const FrontierEval& ev = search_->evals()[size_t(g.frontier)];
  s.reason =
      std::string(g.approach ? "approaching frontier of " : "frontier of ") +
      std::to_string(frontiers_[size_t(g.frontier)].cells.size()) + " cells, path " +
      fmt_m(g.path_m) + (g.approach ? " (no viewpoint)" : "") +
      (ev.looked_from_cells >= 0.0 ? ", seen from " + fmt_m(ev.looked_from_cells * res_m_) : "");
  summary_.done = false;
  summary_.reason = s.reason;
  return s;
}

ExploreStep FrontierExplorer::recovery_step(const RecoveryCommand& rc) {
  ExploreStep s;
  s.waypoint = rc.waypoint;
  s.waypoints.push_back(rc.waypoint);
  s.has_final_heading = rc.has_heading;
  s.final_heading_rad = rc.heading_rad;
  s.reason = rc.kind == RecoveryKind::Sweep
                 ? "sweeping the sonars (turn in place)"
                 : "backing off to " + fmt_m(rc.waypoint.x_m) + ", " + fmt_m(rc.waypoint.y_m);
  summary_.done = false;
  summary_.reason = s.reason;
  return s;
}

}  // namespace hm::mapping

// Design notes.
// Done means: no frontier has a reachable useful viewpoint (at the nominal or the narrower
// margin), no frontier without one has a nearest reachable place the robot has not been to, and
// final_sweeps turns in place found nothing new. Every frontier left is named in the summary with
// the reason: no_viewpoint (e.g. seen through a hole in a mapped wall), blocked (in sight only from
// where the robot cannot go), looked_at (seen from as close as is useful) or given_up.
// Inflation. The robot is 0.10 m in radius and the firmware's own avoidance (VFH on its window,
// collision back-off) keeps it off walls, so the planner blocks only cells within the radius plus
// half a cell of an Occupied cell's centre (2.5 cells at 5 cm): a 0.6 m door keeps 8 free cells
// when mapped exactly, and still a few when the sonar cone smears its jambs. A penalty band of
// 0.15 m beyond keeps paths in the middle. With nothing reachable the margin drops to 0; after a
// back-off (the robot was stuck close to something) it grows for a while.
// Recovery escalates on consecutive stalls of the same window: sweep (turn in place: the eight
// sonars' 15 deg free cones leave gaps a 45 deg turn fills), back off along the trail, give up.
// Real progress resets the escalation.
