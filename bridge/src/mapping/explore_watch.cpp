/// @file
/// Progress watch, recoveries and the pose trail (see explore_watch.hpp).
#include "hm/bridge/mapping/explore_watch.hpp"

#include <cmath>

#include "hm/bridge/geometry/geometry.hpp"

namespace hm::mapping {

int32_t ProgressWatch::update(int64_t known_cells, int64_t goal_id, double path_cells,
                              double dist_cells) {
  bool progress = false;
  if (mark_known_ < 0 || known_cells >= mark_known_ + min_gain_) {
    progress = true;
  }
  auto it = bests_.begin();
  while (it != bests_.end() && it->id != goal_id) ++it;
  if (it == bests_.end()) {
    if (bests_.size() >= kGoals) bests_.erase(bests_.begin());
    bests_.push_back(Best{goal_id, path_cells, dist_cells});
  } else {
    Best b = *it;
    if (path_cells <= b.path - 1.0) {
      b.path = path_cells;
      progress = true;
    }
    if (dist_cells <= b.dist - 1.0) {
      b.dist = dist_cells;
      progress = true;
    }
    bests_.erase(it);
    bests_.push_back(b);
  }
  if (progress) {
    mark_known_ = known_cells;  // the gain counts from the last progress of either kind
  }
  idle_ = progress ? 0 : idle_ + 1;
  return idle_;
}

void Recovery::start_sweep(const Pose2& pose, double turn_rad, int32_t max_plans) {
  kind_ = RecoveryKind::Sweep;
  point_ = Point2{pose.x_m, pose.y_m};
  heading_rad_ = geo::wrap_rad(pose.theta_rad + turn_rad);
  plans_left_ = max_plans;
}

void Recovery::start_back_off(const Point2& target, int32_t max_plans) {
  kind_ = RecoveryKind::BackOff;
  point_ = target;
  plans_left_ = max_plans;
}

bool Recovery::step(const Pose2& pose, double tol_m, double tol_rad, RecoveryCommand& out) {
  if (kind_ == RecoveryKind::None) {
    return false;
  }
  const bool done = kind_ == RecoveryKind::Sweep
                        ? std::abs(geo::wrap_rad(pose.theta_rad - heading_rad_)) <= tol_rad
                        : std::hypot(pose.x_m - point_.x_m, pose.y_m - point_.y_m) <= tol_m;
  if (done || plans_left_ <= 0) {
    kind_ = RecoveryKind::None;
    return false;
  }
  --plans_left_;
  out.kind = kind_;
  out.waypoint = point_;
  out.has_heading = kind_ == RecoveryKind::Sweep;
  out.heading_rad = heading_rad_;
  return true;
}

void PoseTrail::push(const Point2& p) {
  if (points_.size() >= capacity_) {
    points_.erase(points_.begin());
  }
  points_.push_back(p);
}

bool PoseTrail::back_point(const Point2& p, double min_m, Point2& out) const {
  for (auto it = points_.rbegin(); it != points_.rend(); ++it) {
    if (std::hypot(it->x_m - p.x_m, it->y_m - p.y_m) >= min_m) {
      out = *it;
      return true;
    }
  }
  return false;
}

}  // namespace hm::mapping

// Design notes.
// Progress is measured on the map and on the plan, not on the odometry: a robot that turns on the
// spot against a wall moves its wheels but gains nothing. The caller counts cells ever known, so a
// map that flickers at the class thresholds is no progress; the gain is counted from the last
// progress, so a trickle of a few cells a plan (noise at the edges) does not hide a stall. The
// distance to the goal is taken two ways: the path cost (a drive round a wall) and the straight
// line (the firmware's avoidance may deflect the robot along a viewpoint it cannot reach, where
// the path cost to a moving nearest viewpoint jitters). A goal change is not progress by itself,
// and the bests of the last eight goals are kept: a robot swinging between two goals gains no
// cells, gets no closer to either than it already was, and is caught.
// A sweep's target heading is fixed when it starts, so the bridge re-sending the same command
// every plan does not restart the turn. A back-off goes to where the robot was, the one place known
// to be free of obstacles at the robot's size, rather than blindly backwards.
