/// @file
/// Plan timing and the waypoint diff (exploration_control.hpp).
#include "hm/bridge/mapping/exploration_control.hpp"

#include <cmath>
#include <stdexcept>

#include "hm/bridge/geometry/geometry.hpp"

namespace hm::mapping {

ExplorationControl::ExplorationControl(const ExplorationControlConfig& cfg) : cfg_(cfg) {
  if (cfg_.explore != "none") {
    explorer_ = make_explorer(cfg_.explore);
    if (!explorer_) {
      throw std::invalid_argument("unknown exploration strategy '" + cfg_.explore +
                                  "' (frontier, dfs or none)");
    }
  }
}

bool ExplorationControl::due(double now_s) const {
  return explorer_ && !done_ && first_odometry_s_ >= 0.0 &&
         now_s - first_odometry_s_ >= cfg_.warmup_s && now_s >= next_plan_s_;
}

ExploreAction ExplorationControl::plan(GlobalMap& map, const Pose2& pose, double now_s) {
  next_plan_s_ = now_s + cfg_.plan_period_s;
  ++plans_;
  const ExploreStep step = explorer_->step(map, pose);
  if (step.done) {
    done_ = true;
    reason_ = step.reason.empty() ? "nothing left to explore" : step.reason;
    waypoints_.clear();
    has_final_heading_ = false;
    return ExploreAction::Done;
  }
  std::vector<Point2> next = step.waypoints;
  if (next.empty()) next.push_back(step.waypoint);
  if (next.size() > cfg_.max_waypoints) next.resize(cfg_.max_waypoints);
  // A changed final heading (beyond 0.1 rad) is a changed command too.
  const bool heading = step.has_final_heading && next.size() == 1;
  bool changed =
      next.size() != waypoints_.size() || heading != has_final_heading_ ||
      (heading && std::abs(geo::wrap_rad(step.final_heading_rad - final_heading_rad_)) > 0.1);
  const double tol_m = 0.5 * map.resolution_m();
  for (size_t i = 0; !changed && i < next.size(); ++i) {
    changed = std::hypot(next[i].x_m - waypoints_[i].x_m, next[i].y_m - waypoints_[i].y_m) > tol_m;
  }
  if (!changed) return ExploreAction::None;
  waypoints_ = next;
  has_final_heading_ = heading;
  final_heading_rad_ = step.final_heading_rad;
  return ExploreAction::SendWaypoints;
}

bool ExplorationControl::halve_waypoints() {
  if (cfg_.max_waypoints <= 1) return false;
  cfg_.max_waypoints /= 2;
  if (waypoints_.size() > cfg_.max_waypoints) waypoints_.resize(cfg_.max_waypoints);
  return true;
}

}  // namespace hm::mapping
