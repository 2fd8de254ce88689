/// @file
/// A recorded run's wheel odometry and gyro through the live bridge's EKF (OdometryFusion), as
/// handymap-bridge --replay-log does for a range log with a gyro column (docs/log-format.md):
/// the heading from the gyro, the distance from the wheels, the gyro's bias learnt where the
/// wheels stood still.
#pragma once
#include <cstdint>
#include <vector>

#include "hm/bridge/fusion/odometry_fusion.hpp"
#include "hm/bridge/geometry/geometry.hpp"

namespace hm::fusion {

/// One row of a recorded run.
struct WheelGyroRow {
  double t_s = 0.0;     ///< time, s, never decreasing
  geo::Pose2 odometry;  ///< the wheels' dead reckoning (the firmware's odometry of a live run)
  double gyro_z_rad_s = 0.0;  ///< yaw rate, mean since the previous row, CCW positive
  bool has_counts = false;    ///< enc_* given: unchanged counts mark the robot standing
  int64_t enc_left_counts = 0;
  int64_t enc_right_counts = 0;
};

/// The fused run.
struct WheelGyroFusion {
  std::vector<geo::Pose2> poses;  ///< one per row, the frame of the first row's odometry
  uint64_t gyro_samples = 0;      ///< samples the filter used
  uint64_t rest_intervals = 0;    ///< intervals fused as at rest (the bias learnt)
  uint64_t gyro_gated = 0;        ///< intervals whose gyro mean the filter refused
  double gyro_bias_rad_s = 0.0;   ///< the bias estimate at the end
};

/// Runs @p rows through an OdometryFusion made with @p cfg: each row's gyro rate is a sample at
/// its time, then its odometry an interval ending there. With counts, a row whose counts equal
/// the previous row's stands (motors taken off), and standing rows are gathered three at a time
/// into one interval, so that the filter's rest test sees the gyro's bias. Returns the fused pose
/// after every row (the first row's odometry for the first).
WheelGyroFusion fuse_wheel_gyro(const std::vector<WheelGyroRow>& rows,
                                const OdometryFusionConfig& cfg = OdometryFusionConfig{});

}  // namespace hm::fusion
