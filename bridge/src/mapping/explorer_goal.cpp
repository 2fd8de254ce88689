/// @file
/// The frontier explorer's goals: which frontier a goal belongs to, arrival at a viewpoint, the
/// waypoints sent and the recovery commands (see explorer.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "hm/bridge/mapping/explorer.hpp"

namespace hm::mapping {

namespace {

std::string fmt_m(double m) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f m", m);
  return buf;
}

}  // namespace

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
  mark_disc(at, radius_m, mem_.approached);
}

void FrontierExplorer::mark_disc(Cell at, double radius_m, CellLayer<uint8_t>& layer) {
  const int32_t r = static_cast<int32_t>(std::ceil(radius_m / res_m_));
  for (int32_t dy = -r; dy <= r; ++dy) {
    for (int32_t dx = -r; dx <= r; ++dx) {
      const Cell c{at.x + dx, at.y + dy};
      if (dx * dx + dy * dy <= r * r && view_.contains(c)) layer.at(view_.index_of(c)) = 1;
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
  const bool facing = std::abs(geo::wrap_rad(pose.theta_rad - goal_heading_rad_)) <= kHeadingTolRad;
  if (!facing && arrived_plans_ < 3) {
    return;  // let the firmware finish its turn towards the target
  }
  if (goal_approach_) {
    mark_approached(goal_viewpoint_, cfg_.approach_radius_m);
    approach_done_ = true;
  }
  if (goal_probe_) {
    mark_disc(goal_target_, cfg_.probe_radius_m, mem_.probed);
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

ExploreStep FrontierExplorer::goal_step(const ViewGoal& g, const Pose2& pose) {
  const std::vector<Cell> path = search_->field().path_to(g.viewpoint);
  const std::vector<Cell> wps = simplify_costed(
      cost_, path, cfg_.max_waypoints - (g.probe && cfg_.max_waypoints > 1 ? 1 : 0));
  ExploreStep s;
  for (const Cell& c : wps) {
    s.waypoints.push_back(map_centre(c));
  }
  if (s.waypoints.empty()) {
    s.waypoints.push_back(map_centre(g.viewpoint_cell));
  }
  if (g.visit) {
    overshoot(pose, s.waypoints);
  }
  if (g.probe) {
    s.waypoints.push_back(map_centre(g.target));
  }
  s.waypoint = s.waypoints.front();
  const Point2 v = map_centre(g.viewpoint_cell);
  const Point2 t = map_centre(g.target);
  if (g.target != g.viewpoint_cell && !g.probe) {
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
  goal_probe_ = g.probe;
  goal_target_ = g.target;
  goal_viewpoint_ = g.probe ? g.target : g.viewpoint_cell;
  goal_heading_rad_ = s.has_final_heading ? s.final_heading_rad : pose.theta_rad;
  const FrontierEval& ev = search_->evals()[size_t(g.frontier)];
  s.reason =
      std::string(g.probe      ? "probing towards frontier of "
                  : g.approach ? "approaching frontier of "
                  : g.visit    ? "standing on frontier of "
                               : "frontier of ") +
      std::to_string(frontiers_[size_t(g.frontier)].cells.size()) + " cells, path " +
      fmt_m(g.path_m) + (g.approach ? " (no viewpoint)" : "") +
      (ev.looked_from_cells >= 0.0 ? ", seen from " + fmt_m(ev.looked_from_cells * res_m_) : "");
  summary_.done = false;
  summary_.reason = s.reason;
  return s;
}

bool FrontierExplorer::probe_passable(Cell from, Cell to) const {
  // At every point of the segment, every chord through it between Occupied cells (Unknown
  // passes) must hold the robot's width. The shortest chord is the gap's width whatever the
  // segment's angle: across a corridor, along the wall in a doorway (a chord across the segment
  // alone leaves a thin wall crossed obliquely through its gap). No cell to spare: sonar arcs
  // thicken the walls of a gap inwards (narrow_passages, noise-free robot: a 0.5 m passage maps
  // 0.225 m wide at its mouth, and with a cell to spare on each side no probe ever went in; the
  // explorer called it done at coverage 0.38), and a probe is an attempt under the firmware's
  // own avoidance, which steers on the real gap, given up like any goal when it stalls.
  const Point2 a = map_centre(from);
  const Point2 b = map_centre(to);
  const double len = geo::distance_m(a, b);
  if (len < 1e-6) return true;
  const double ux = (b.x_m - a.x_m) / len;
  const double uy = (b.y_m - a.y_m) / len;
  const double need_m = 2.0 * cfg_.robot_radius_m;
  const double step = 0.5 * res_m_;
  // Lone Occupied cells do not narrow the gap (solid_occupied, viewpoints.hpp).
  auto occupied = [&](double x, double y) {
    return solid_occupied(obst_view_, Cell{static_cast<int32_t>(std::floor(x / res_m_)),
                                           static_cast<int32_t>(std::floor(y / res_m_))});
  };
  constexpr int kChords = 8;  // every 22.5 degrees
  for (double d = 0.0; d <= len; d += step) {
    const double px = a.x_m + d * ux;
    const double py = a.y_m + d * uy;
    for (int k = 0; k < kChords; ++k) {
      const double ang = geo::kPi * k / kChords;
      const double cx = std::cos(ang);
      const double cy = std::sin(ang);
      double width = 0.0;
      for (const double side : {1.0, -1.0}) {
        double e = 0.0;
        while (width + e < need_m && !occupied(px + side * e * cx, py + side * e * cy)) e += step;
        width += e;
      }
      if (width < need_m - 1e-9) return false;  // (the widths are sums of half cells)
    }
  }
  return true;
}

void FrontierExplorer::overshoot(const Pose2& pose, std::vector<Point2>& wps) const {
  // A visit drives through the frontier cell into the unknown beyond, as far as nothing mapped
  // occupied lies on the way: the sonars gave nothing there, so only the robot's own footprint
  // (and the firmware's avoidance, which sees what the map does not yet hold) can clear it.
  const Point2 end = wps.back();
  const Point2 from = wps.size() >= 2 ? wps[wps.size() - 2] : Point2{pose.x_m, pose.y_m};
  const double len = geo::distance_m(from, end);
  if (len < 1e-6) return;
  const double ux = (end.x_m - from.x_m) / len;
  const double uy = (end.y_m - from.y_m) / len;
  const double step = 0.5 * res_m_;
  const double clear = cfg_.robot_radius_m + res_m_;
  double reach = 0.0;
  for (double d = step; d <= cfg_.visit_overshoot_m + 1e-9; d += step) {
    // The robot's disc at the new end must hold no Occupied cell.
    const Point2 p{end.x_m + d * ux, end.y_m + d * uy};
    const int32_t r = static_cast<int32_t>(std::ceil(clear / res_m_));
    const Cell pc{static_cast<int32_t>(std::floor(p.x_m / res_m_)),
                  static_cast<int32_t>(std::floor(p.y_m / res_m_))};
    bool hit = false;
    for (int32_t dy = -r; dy <= r && !hit; ++dy) {
      for (int32_t dx = -r; dx <= r && !hit; ++dx) {
        const Cell c{pc.x + dx, pc.y + dy};
        hit = dx * dx + dy * dy <= r * r && obst_view_.at(c) == CellClass::Occupied;
      }
    }
    if (hit) break;
    reach = d;
  }
  wps.back() = Point2{end.x_m + reach * ux, end.y_m + reach * uy};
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
