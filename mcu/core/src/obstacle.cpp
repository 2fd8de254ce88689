/// @file
/// Sonar-ring obstacle classification (contract in hm/core/obstacle.hpp).
#include "hm/core/obstacle.hpp"

namespace hm {
namespace {

ObstacleLevel level_of(uint16_t nearest_mm, const ObstacleThresholds& t) {
  if (nearest_mm <= t.close_mm) return ObstacleLevel::Close;
  if (nearest_mm <= t.far_mm) return ObstacleLevel::Far;
  return ObstacleLevel::Clear;
}

}  // namespace

ObstacleState classify_obstacles(const SonarMount* mounts, const RangeSample* readings,
                                 uint8_t count, const ObstacleThresholds& t) {
  uint16_t front = 0xFFFFu;
  uint16_t left = 0xFFFFu;
  uint16_t right = 0xFFFFu;
  for (uint8_t i = 0; i < count; ++i) {
    if (readings[i].status != Status::Ok) continue;
    const int16_t a = static_cast<int16_t>(mounts[i].angle_bam);
    const int32_t abs_a = a < 0 ? -static_cast<int32_t>(a) : a;
    const uint16_t r = readings[i].range_mm;
    if (abs_a <= t.front_half_bam) {
      if (r < front) front = r;
    } else if (abs_a <= t.side_max_bam) {
      uint16_t& side = a > 0 ? left : right;
      if (r < side) side = r;
    }
  }
  ObstacleState s;
  s.front = level_of(front, t);
  s.left = level_of(left, t);
  s.right = level_of(right, t);
  s.front_mm = front;
  s.left_mm = left;
  s.right_mm = right;
  return s;
}

ObstacleSummary summarize_obstacles(const ObstacleState& s) {
  if (s.front == ObstacleLevel::Close) return ObstacleSummary::FrontClose;
  if (s.left == ObstacleLevel::Close) return ObstacleSummary::LeftClose;
  if (s.right == ObstacleLevel::Close) return ObstacleSummary::RightClose;
  if (s.front == ObstacleLevel::Far) return ObstacleSummary::FrontFar;
  if (s.left == ObstacleLevel::Far) return ObstacleSummary::LeftFar;
  if (s.right == ObstacleLevel::Far) return ObstacleSummary::RightFar;
  return ObstacleSummary::Clear;
}

}  // namespace hm
