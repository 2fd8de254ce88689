/// @file
/// Pseudo-scans: a ring of eight sonars gives eight points per firing, far too few to match, so
/// the readings of a short stretch of motion (about 0.5 m or 45 degrees of turn) are gathered in
/// the frame of the fused pose at the stretch's end (the anchor), using the fused relative motion
/// inside the stretch (wheels and gyro, accurate over half a metre). Readings are stored compactly
/// (StoredReading, 10 bytes) relative to the anchor, so a keyframe can be re-rendered at a
/// corrected anchor pose after a loop closure.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hm/bridge/mapping/scan_registration.hpp"
#include "hm/bridge/mapping/sonar_model.hpp"

namespace hm::slam {

using geo::Pose2;

/// One sonar reading relative to its anchor pose (10 bytes).
struct StoredReading {
  int16_t x_mm = 0;  ///< sensor position in the anchor frame, mm
  int16_t y_mm = 0;
  uint16_t heading_bam = 0;        ///< beam axis in the anchor frame, binary angle
  uint16_t range_mm = 0;           ///< measured range, mm; 0 = no echo
  uint16_t half_angle_e4_rad = 0;  ///< cone half-angle, 1e-4 rad
};
static_assert(sizeof(StoredReading) == 10, "StoredReading is 10 bytes");

/// The reading in the map frame for anchor pose anchor.
mapping::SonarReading world_reading(const Pose2& anchor, const StoredReading& r);
/// Sensor pose of r in its anchor frame (m, rad).
Pose2 sensor_pose(const StoredReading& r);

/// The gathered readings of one stretch of motion.
struct PseudoScan {
  double time_s = 0.0;                  ///< bridge clock of the last batch (the anchor's time), s
  Pose2 anchor;                         ///< fused pose at time_s (map frame)
  std::vector<StoredReading> readings;  ///< in arrival order, echoes and no-echoes
  double path_m = 0.0;                  ///< distance driven inside the stretch, m
  double turn_rad = 0.0;                ///< absolute heading change summed inside the stretch, rad
  double duration_s = 0.0;              ///< first to last batch, s
  uint32_t batches = 0;                 ///< SonarScan batches gathered
  size_t echoes() const;                ///< readings with an echo
};

/// When a stretch ends.
struct WindowConfig {
  double path_m = 0.5;      ///< distance driven
  double turn_rad = 0.785;  ///< heading change (45 degrees)
  double max_s = 8.0;       ///< time since the stretch's first batch (a robot at rest)
  size_t max_readings = 600;
};

/// Gathers batches into a PseudoScan. Not thread-safe.
class ScanWindow {
 public:
  explicit ScanWindow(const WindowConfig& cfg = WindowConfig{}) : cfg_(cfg) {}

  /// Adds one batch: n readings taken at t_s (bridge clock) from robot pose robot (fused, map
  /// frame), with the mounts by sensor index (readings of an unknown index are skipped).
  void add(double t_s, const Pose2& robot, const std::vector<mapping::SonarMount>& mounts,
           const mapping::RangeReading* readings, size_t n);
  /// True when the stretch is long enough (distance, turn, time or readings).
  bool full() const;
  bool empty() const { return batches_ == 0; }
  /// Closes the stretch: its readings relative to the last batch's pose. Starts a new one.
  PseudoScan take();
  /// The fused pose jumped from before to after (a correction): the stored poses move with it,
  /// so the stretch's relative geometry stays the odometry's.
  void on_fused_pose_jumped(const Pose2& before, const Pose2& after);

 private:
  struct Raw {
    Pose2 sensor;  ///< map frame (fused)
    double range_m;
    double half_angle_rad;
    bool echo;
  };
  WindowConfig cfg_;
  std::vector<Raw> raw_;
  Pose2 last_robot_;
  double first_s_ = 0.0;
  double last_s_ = 0.0;
  double path_m_ = 0.0;
  double turn_rad_ = 0.0;
  uint32_t batches_ = 0;
};

/// The rigid move that takes pose before to pose after, applied to p: after * before^-1 * p.
Pose2 moved_with(const Pose2& before, const Pose2& after, const Pose2& p);

}  // namespace hm::slam
