/// @file
/// ExplorationControl: when to plan and what to tell the firmware. Runs the explorer at its plan
/// period once the robot's pose has been fused for a warm-up time, keeps the waypoints last sent
/// and reports when they changed (by more than half a cell, or a final heading by more than
/// 0.1 rad) or exploration is over.
#pragma once
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "hm/bridge/mapping/explorer.hpp"
#include "hm/bridge/mapping/global_map.hpp"

namespace hm::mapping {

/// Tuning of an ExplorationControl (times in the caller's clock, s).
struct ExplorationControlConfig {
  std::string explore = "frontier";  ///< "frontier", "dfs" or "none" (the firmware wanders alone)
  double plan_period_s = 1.0;        ///< explorer step period
  double warmup_s = 2.0;             ///< no planning (nor "done") before this much odometry
  size_t max_waypoints = 8;          ///< points per Waypoints message (halved on an Ack Full)
};

/// What the caller should send after a step().
enum class ExploreAction { None, SendWaypoints, Done };

/// The exploration side of the bridge. Not thread-safe.
class ExplorationControl {
 public:
  /// Throws std::invalid_argument for an unknown cfg.explore.
  explicit ExplorationControl(const ExplorationControlConfig& cfg);

  /// Odometry arrived at now_s (the first one starts the warm-up).
  void on_odometry(double now_s) {
    if (first_odometry_s_ < 0.0) first_odometry_s_ = now_s;
  }
  /// True when a plan is due at now_s (an explorer exists, not done, warm-up over, period over).
  bool due(double now_s) const;
  /// Plans from pose on map at now_s. Done: waypoints() is cleared (send the empty list and stop
  /// the robot). SendWaypoints: waypoints() or the final heading changed.
  ExploreAction plan(GlobalMap& map, const Pose2& pose, double now_s);
  /// The firmware's waypoint list was full: halves max_waypoints (down to 1) and trims
  /// waypoints(). Returns false when it was already 1 (nothing to resend).
  bool halve_waypoints();

  bool enabled() const { return explorer_ != nullptr; }
  bool done() const { return done_; }
  const std::string& reason() const { return reason_; }
  const Explorer* explorer() const { return explorer_.get(); }
  /// The waypoints last planned (map frame, m; empty = none).
  const std::vector<Point2>& waypoints() const { return waypoints_; }
  /// True when the plan is a single waypoint with a heading to turn to on arrival (send it as a
  /// Goal with kGoalHasHeading: a turn in place when the point is where the robot stands).
  bool has_final_heading() const { return has_final_heading_; }
  /// That heading (map frame, rad); meaningful only when has_final_heading().
  double final_heading_rad() const { return final_heading_rad_; }
  size_t max_waypoints() const { return cfg_.max_waypoints; }
  const std::string& strategy() const { return cfg_.explore; }
  uint64_t plans() const { return plans_; }

 private:
  ExplorationControlConfig cfg_;
  std::unique_ptr<Explorer> explorer_;
  double first_odometry_s_ = -1.0;
  double next_plan_s_ = 0.0;
  std::vector<Point2> waypoints_;
  bool has_final_heading_ = false;
  double final_heading_rad_ = 0.0;
  bool done_ = false;
  std::string reason_;
  uint64_t plans_ = 0;
};

}  // namespace hm::mapping
