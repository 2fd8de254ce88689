/// @file
/// The frontier explorer's step: plan, watch progress, recover or finish (see explorer.hpp; the
/// reasoning is at the end of this file). The map-reading part is explorer_map.cpp, goals and
/// waypoints explorer_goal.cpp, the summary explorer_summary.cpp.
#include "hm/bridge/mapping/explorer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace hm::mapping {

namespace {

constexpr int32_t kSweepPlans = 3;  // a 120 deg turn takes well under one plan period
constexpr int32_t kBackOffPlans = 8;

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
  // Frontiers looked at as closely as is useful and still deep are stood on, once sonar readings
  // have come in (a silent ring looked at nothing; see the notes at the end).
  const bool visits = sensing_;
  for (size_t m = 0; m < margins.size(); ++m) {
    CostParams cp;
    cp.blocked_radius_cells = radius_cells + margins[m];
    cp.soft_radius_cells = cp.blocked_radius_cells + cfg_.soft_band_m / res_m_;
    cp.soft_penalty = cfg_.soft_penalty;
    make_cost_grid(obst_view_, clearance_, cp, cost_);
    open_trodden();
    carve_escape(obst_view_, robot, static_cast<int32_t>(std::ceil(0.4 / res_m_)), cost_);
    g = search_->evaluate(frontiers_, sight_, cost_, mem_, robot, pose.theta_rad, res_m_, keep,
                          visits);
    if (g.valid) {
      summary_.wide_plans += margins[m] > cfg_.margin_cells ? 1u : 0u;
      summary_.narrow_plans += margins[m] < cfg_.margin_cells ? 1u : 0u;
      summary_.visits += g.visit && g.frontier != last_visit_frontier_ ? 1u : 0u;
      last_visit_frontier_ = g.visit ? g.frontier : -1;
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
  g = search_->approach(cost_, obst_view_, mem_, res_m_, keep_f, p_hysteresis_cells(),
                        [this](Cell from, Cell to) { return probe_passable(from, to); });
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
  if (g.probe) {
    mark_disc(g.target, cfg_.probe_radius_m, mem_.probed);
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
  mark_disc(robot, cfg_.visit_radius_m, mem_.stood);
  mark_disc(robot, cfg_.robot_radius_m - 0.5 * res_m_, swept_);
  tread(robot);
  RecoveryCommand rc;
  if (recovery_.step(pose, cfg_.reach_m, kHeadingTolRad, rc)) {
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
        if (recovery_.step(pose, cfg_.reach_m, kHeadingTolRad, rc)) return recovery_step(rc);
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
    if (escalate(g, pose) && recovery_.step(pose, cfg_.reach_m, kHeadingTolRad, rc)) {
      return recovery_step(rc);
    }
    // Given up (or the recovery ended at once): plan again without it.
  }
  return done_step();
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
// Visits. A look is geometry (the cell lay in a cone within range), not proof that the sonar
// resolved what lies beyond: down a corridor longer than the sonar's range every beam along it
// returns no echo, which clears only a thin band (sonar_model.cpp), and beams along its walls
// meet them at grazing incidence and are lost too. Such a frontier is looked at from 0.4 m and
// stays unknown; the old rule called it done and ended exploration with half a corridor loop
// unseen. A frontier cell looked at as closely as is useful that is still deep becomes a goal to
// stand on (Yamauchi's original frontier goal), in the open only (beyond the penalty band: along
// a wall it is a sliver the sonar met at a slant), and the robot drives visit_overshoot_m on
// into the unknown: its footprint is cleared as it goes (prepare()), the side sonars meet the
// corridor walls head-on, and the firmware's avoidance sees what the map does not hold yet. The
// stood layer (radius below the cleared footprint) keeps it from standing twice on one cell, so
// it creeps on as long as the creeping uncovers new frontier and stops when it does not. Without
// any sonar reading (a silent ring) there are no visits: nothing was looked at.
// Probes. A Blocked frontier is in sight through a gap that the inflated grid closes (a 0.6 m
// door whose jambs the cone smeared inward). Once its nearest reachable place has been reached,
// the robot may try the gap itself, if it is at least the robot's width clear of solid Occupied
// cells all along (probe_passable(), which says why no spare cell): it drives from that place to
// the frontier cell and the firmware's VFH finds the real door. A probe that arrives or is given up
// marks probe_radius_m around its target as probed.
// Swept and trodden cells. Cells under the robot's body at any step are never obstacles for
// planning or sight, and the line its centre drove is never blocked on the cost grid: the robot
// was there and fitted, so a door it came through stays open however its jambs were smeared in.
