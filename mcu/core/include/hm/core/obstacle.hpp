/// @file
/// Obstacle state from the sonar ring, as the HandyBoard lab defines it: for the front, left and
/// right of the robot, "close", "far" or "clear", and one summary state for reactive behaviours.
/// A sonar belongs to the front when its mount angle is within +-front_half_bam of straight
/// ahead, to the left / right when it looks further out on that side but not more than
/// side_max_bam from ahead; sonars beyond side_max_bam (rear) are ignored. Readings that are not
/// Ok (no echo, rejected) count as clear.
#pragma once
#include <stdint.h>

#include "hm/core/fixed.hpp"
#include "hm/core/sonar_ray.hpp"

namespace hm {

/// How near the nearest echo of one side is.
enum class ObstacleLevel : uint8_t { Clear = 0, Far = 1, Close = 2 };

/// Per-side levels.
struct ObstacleState {
  ObstacleLevel front;
  ObstacleLevel left;
  ObstacleLevel right;
  uint16_t front_mm;  ///< nearest echo in front (0xFFFF: none); same for the sides
  uint16_t left_mm;
  uint16_t right_mm;
};

/// The lab's single state: the most urgent of the per-side levels (close before far, then
/// front, left, right).
enum class ObstacleSummary : uint8_t {
  Clear = 0,
  FrontClose,
  LeftClose,
  RightClose,
  FrontFar,
  LeftFar,
  RightFar,
};

/// Thresholds of the classification.
struct ObstacleThresholds {
  uint16_t close_mm;       ///< echo at or below: Close
  uint16_t far_mm;         ///< echo at or below (and above close_mm): Far
  bam16_t front_half_bam;  ///< half-width of the front sector
  bam16_t side_max_bam;    ///< side sectors end here (from straight ahead)
};

/// Defaults: close 300 mm, far 800 mm, front +-30 deg, sides to +-135 deg.
constexpr ObstacleThresholds kDefaultObstacleThresholds = {300, 800, 5461, 24576};

/// Classifies @p count readings taken by the sonars at @p mounts (same order). Never fails;
/// count 0 gives all Clear.
ObstacleState classify_obstacles(const SonarMount* mounts, const RangeSample* readings,
                                 uint8_t count, const ObstacleThresholds& thresholds);
/// The single lab state of @p state.
ObstacleSummary summarize_obstacles(const ObstacleState& state);

}  // namespace hm
