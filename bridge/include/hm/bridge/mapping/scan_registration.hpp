/// @file
/// ScanRegistration: puts sonar readings on the map at the fused pose of their time. The firmware
/// stamps each batch of readings with its own pose at the batch's start; the fused pose for it is
/// the fused pose of the latest odometry at or before that time composed with the firmware's
/// motion since then (the firmware's odometry is smooth over a few hundred ms, the fused pose is
/// right in the long run).
#pragma once
#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

#include "hm/bridge/mapping/global_map.hpp"
#include "hm/bridge/mapping/sonar_model.hpp"

namespace hm::mapping {

/// One range reading of a batch, by sensor index (already checked: an echo at range_m, or none).
struct RangeReading {
  uint8_t sensor_index = 0;
  double range_m = 0.0;  ///< measured range, m (ignored when !echo)
  bool echo = true;      ///< false: no echo within the sensor's range (timeout)
};

/// Pose history and sonar integration. Not thread-safe.
class ScanRegistration {
 public:
  /// Pose records kept (6 s of odometry at 10 Hz).
  static constexpr size_t kMaxRecords = 64;

  /// Sonar mounts by sensor index (robot frame).
  void set_mounts(std::vector<SonarMount> mounts) { mounts_ = std::move(mounts); }
  const std::vector<SonarMount>& mounts() const { return mounts_; }

  /// Records the firmware's pose fw and the fused pose at firmware time fw_time_ms (ms).
  void add_pose(uint32_t fw_time_ms, const Pose2& fw, const Pose2& fused);
  /// The firmware shifted its pose by (dx, dy, dtheta) after the last record: adds a record with
  /// the same time and fused pose and the shifted firmware pose (batches taken after the shift
  /// carry shifted poses).
  void on_firmware_pose_shifted(double dx_m, double dy_m, double dtheta_rad);
  /// The fused pose jumped from before to after (a map correction): every recorded fused pose
  /// moves rigidly with it, so batches stamped before the jump but arriving after it are placed
  /// consistently with the ones after.
  void on_fused_pose_jumped(const Pose2& before, const Pose2& after);
  /// Forgets the history (the firmware rebooted: its clock restarted).
  void clear() { records_.clear(); }

  /// Fused pose for a firmware pose fw taken at fw_time_ms: the latest record at or before that
  /// time (of two with the same time, the one whose firmware pose is nearer fw) composed with
  /// the firmware's motion from it to fw; fw itself when there is no record.
  Pose2 fused_at(uint32_t fw_time_ms, const Pose2& fw) const;

  /// Integrates n readings taken from firmware pose fw at fw_time_ms into map. Readings whose
  /// sensor index has no mount are skipped. Returns the number of readings integrated.
  size_t integrate(GlobalMap& map, uint32_t fw_time_ms, const Pose2& fw,
                   const RangeReading* readings, size_t n) const;

 private:
  struct PoseRecord {
    uint32_t fw_time_ms;
    Pose2 fw;
    Pose2 fused;
  };
  std::deque<PoseRecord> records_;
  std::vector<SonarMount> mounts_;
};

}  // namespace hm::mapping
