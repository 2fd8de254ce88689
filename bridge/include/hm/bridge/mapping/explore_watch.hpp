/// @file
/// Watching exploration make progress, and what to do when it does not: a progress watch (known
/// cells gained, path cost to the goal falling) and the recovery manoeuvres the explorer sends
/// instead of a goal (turn in place to sweep the sonars, back off along the way the robot came).
/// Time is counted in plans (the bridge plans once a second).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hm/bridge/mapping/cell.hpp"

namespace hm::mapping {

/// Progress: the cells ever known grew by at least min_gain_cells since the last progress, or the
/// path cost or the straight-line distance to the goal fell at least one cell below the best seen
/// for that goal. Bests are kept for the last few goals, so a robot swinging between two goals
/// (A, B, A, ...) makes no progress by coming back; a goal change alone is no progress either.
class ProgressWatch {
 public:
  /// min_gain_cells >= 1.
  explicit ProgressWatch(int64_t min_gain_cells = 40) : min_gain_(min_gain_cells) {}
  /// Feeds one plan: cells ever known (non-decreasing), a stable id of the goal (the caller gives
  /// the same id while it judges the goal the same) and the path cost and straight-line distance
  /// to it (cells). Returns the plans since the last progress (0: progress now).
  int32_t update(int64_t known_cells, int64_t goal_id, double path_cells, double dist_cells);
  /// Starts a new window (after a recovery): the idle count goes to 0, the bests are kept.
  void restart() { idle_ = 0; }
  /// Plans since the last progress.
  int32_t idle() const { return idle_; }
  /// Newly known cells that count as progress.
  int64_t min_gain_cells() const { return min_gain_; }

 private:
  struct Best {
    int64_t id;
    double path;
    double dist;
  };
  static constexpr std::size_t kGoals = 8;
  int64_t min_gain_;
  int64_t mark_known_ = -1;
  std::vector<Best> bests_;  ///< most recent last
  int32_t idle_ = 0;
};

/// Kinds of recovery, also the counters' index.
enum class RecoveryKind : uint8_t { None = 0, Sweep, BackOff };

/// What a recovery asks the robot to do this plan.
struct RecoveryCommand {
  Point2 waypoint;           ///< world m
  bool has_heading = false;  ///< turn to heading_rad at the waypoint
  double heading_rad = 0.0;
  RecoveryKind kind = RecoveryKind::None;
};

/// One recovery at a time: a sweep turns in place by a fixed angle (the target heading is fixed
/// at the start, so repeating the command does not keep the robot turning); a back-off drives to
/// a point the robot passed. Each ends when done (heading within tol_rad, point within tol_m) or
/// after max_plans plans.
class Recovery {
 public:
  /// Starts a sweep from pose by turn_rad (wrapped into (-pi, pi]).
  void start_sweep(const Pose2& pose, double turn_rad, int32_t max_plans);
  /// Starts a back-off to target (world m).
  void start_back_off(const Point2& target, int32_t max_plans);
  /// True while a recovery runs.
  bool active() const { return kind_ != RecoveryKind::None; }
  /// The running recovery's kind.
  RecoveryKind kind() const { return kind_; }
  /// One plan of the running recovery for a robot at pose: fills out and returns true, or ends the
  /// recovery and returns false (finished or out of plans). tol_m, tol_rad > 0.
  bool step(const Pose2& pose, double tol_m, double tol_rad, RecoveryCommand& out);
  /// Stops the running recovery.
  void cancel() { kind_ = RecoveryKind::None; }

 private:
  RecoveryKind kind_ = RecoveryKind::None;
  Point2 point_;
  double heading_rad_ = 0.0;
  int32_t plans_left_ = 0;
};

/// The last positions the robot planned from, newest last, at most capacity of them; picks where
/// to back off to.
class PoseTrail {
 public:
  /// capacity >= 1.
  explicit PoseTrail(std::size_t capacity = 30) : capacity_(capacity) {}
  /// Records a position (world m).
  void push(const Point2& p);
  /// The newest recorded position at least min_m from p; false when none is.
  bool back_point(const Point2& p, double min_m, Point2& out) const;

 private:
  std::size_t capacity_;
  std::vector<Point2> points_;
};

}  // namespace hm::mapping
