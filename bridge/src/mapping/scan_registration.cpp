/// @file
/// Pose history and sonar integration (scan_registration.hpp).
#include "hm/bridge/mapping/scan_registration.hpp"

#include <cmath>

namespace hm::mapping {

void ScanRegistration::add_pose(uint32_t fw_time_ms, const Pose2& fw, const Pose2& fused) {
  records_.push_back(PoseRecord{fw_time_ms, fw, fused});
  while (records_.size() > kMaxRecords) records_.pop_front();
}

void ScanRegistration::on_firmware_pose_shifted(double dx_m, double dy_m, double dtheta_rad) {
  if (records_.empty()) return;
  PoseRecord r = records_.back();
  r.fw.x_m += dx_m;
  r.fw.y_m += dy_m;
  r.fw.theta_rad = geo::wrap_rad(r.fw.theta_rad + dtheta_rad);
  records_.push_back(r);
}

void ScanRegistration::on_fused_pose_jumped(const Pose2& before, const Pose2& after) {
  for (PoseRecord& r : records_) r.fused = geo::compose(after, geo::relative(before, r.fused));
}

Pose2 ScanRegistration::fused_at(uint32_t fw_time_ms, const Pose2& fw) const {
  const PoseRecord* best = nullptr;
  for (auto it = records_.rbegin(); it != records_.rend(); ++it) {
    if (best != nullptr && it->fw_time_ms != best->fw_time_ms) break;
    if (it->fw_time_ms > fw_time_ms) continue;
    // Two records share a time when a correction was applied after that odometry: take the one
    // whose firmware pose is nearer the batch's (the batch's snapshot is before or after it).
    if (best == nullptr || std::hypot(it->fw.x_m - fw.x_m, it->fw.y_m - fw.y_m) <
                               std::hypot(best->fw.x_m - fw.x_m, best->fw.y_m - fw.y_m)) {
      best = &*it;
    }
  }
  if (best == nullptr && !records_.empty()) best = &records_.front();
  if (best == nullptr) return fw;
  return geo::compose(best->fused, geo::relative(best->fw, fw));
}

size_t ScanRegistration::integrate(GlobalMap& map, uint32_t fw_time_ms, const Pose2& fw,
                                   const RangeReading* readings, size_t n) const {
  const Pose2 robot = fused_at(fw_time_ms, fw);
  size_t used = 0;
  for (size_t i = 0; i < n; ++i) {
    const RangeReading& r = readings[i];
    if (r.sensor_index >= mounts_.size()) continue;
    map.integrate_sonar(make_reading(robot, mounts_[r.sensor_index], r.range_m, r.echo));
    ++used;
  }
  return used;
}

}  // namespace hm::mapping
