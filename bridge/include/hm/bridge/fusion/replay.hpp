/// @file
/// Replay of logged IMU and wheel odometry: a CSV IMU source (HandyMap's own columns, or the
/// robot_localization bag exports in shared/cases/external via an adapter), an odometry CSV
/// loader, and a driver that runs the EKF over both streams in time order.
#pragma once

#include "hm/bridge/fusion/ekf.hpp"
#include "hm/bridge/fusion/imu.hpp"

#include <array>
#include <string>
#include <vector>

namespace hm::fusion {

/// Replayed IMU log. Two formats, told apart by the header line:
/// - HandyMap: columns time_s, gyro_z_rad_s (required), accel_x_m_s2, accel_y_m_s2, mag_x_ut,
///   mag_y_ut (optional; an empty mag field means no magnetometer sample). Values are already
///   in base_link; the mount is ignored.
/// - robot_localization export (bag_time, stamp, frame_id, qx..qw, wx..wz, ax..az, *_var_*):
///   time_s = stamp; rates, accelerations and the attitude are rotated into base_link with the
///   mount; variances of the base z axis are taken from the rotated diagonals.
class CsvImuReplay final : public ImuSource {
 public:
  enum class Format : uint8_t { HandyMap = 0, RobotLocalization = 1 };

  /// Loads the whole file. Returns Ok; Invalid when it cannot be opened (last_error() names the
  /// path and errno text) or the header lacks required columns; BadLength on a row with the
  /// wrong number of fields or a non-numeric value (last_error() gives the line number).
  Status open(const std::string& path, const ImuMount& mount = ImuMount());
  /// Returns Ok with the next row, or Empty at the end of the log.
  Status next(ImuSample& out) override;
  const std::string& last_error() const override { return error_; }
  Format format() const { return format_; }
  size_t size() const { return samples_.size(); }  ///< rows loaded

 private:
  std::vector<ImuSample> samples_;
  size_t next_ = 0;
  Format format_ = Format::HandyMap;
  std::string error_;
};

/// One wheel odometry message (robot_localization nav_msgs/Odometry export).
struct OdomSample {
  double time_s = 0.0;  ///< header stamp, s
  double x_m = 0.0;     ///< integrated pose in odom (the wheel controller's own)
  double y_m = 0.0;
  double yaw_rad = 0.0;
  double vx_m_s = 0.0;    ///< forward speed in base_link
  double wz_rad_s = 0.0;  ///< yaw rate in base_link
};

/// Loads a robot_localization odometry CSV (stamp, x, y, qx..qw, vx, wz columns by name).
/// Returns Ok, or Invalid / BadLength with error set as CsvImuReplay::open does.
Status load_odom_csv(const std::string& path, std::vector<OdomSample>& out, std::string& error);

/// How the replay driver feeds the filter.
struct ReplayOptions {
  EkfConfig ekf;                   ///< filter tuning (odometry noise per metre, gates, ...)
  bool fuse_gyro = true;           ///< gyro z updates
  bool fuse_imu_heading = true;    ///< AHRS yaw as an absolute heading update
  bool project_on_slope = true;    ///< planar distance = forward distance x cos(pitch)
  double gyro_var_rad2_s2 = 4e-4;  ///< used when the log gives no gyro variance
  double heading_var_rad2 = 1e-3;  ///< used when the log gives no heading variance
  double bias_var_rad2_s2 = 1e-4;  ///< initial gyro bias variance, (rad/s)^2
};

/// End figures of one replay.
struct ReplayResult {
  double x_m = 0.0;  ///< fused end position, odom frame (starts at the origin)
  double y_m = 0.0;
  double theta_rad = 0.0;
  double gyro_bias_rad_s = 0.0;
  double odom_end_x_m = 0.0;  ///< the odometry log's own end position, for comparison
  double odom_end_y_m = 0.0;
  size_t odom_samples = 0;
  size_t imu_samples = 0;
  std::array<MeasCounters, kMeasKinds> counters{};  ///< indexed by Meas
};

/// Runs the EKF over odom (time-ordered) and imu: each odometry interval is predicted with the
/// trapezoidal increment, then the IMU samples stamped inside it are fused (positive lag).
/// The filter starts at the origin at the first odometry stamp, heading from the first IMU
/// attitude when available. Returns Ok, Empty if odom has fewer than 2 samples, or the IMU
/// source's failure (error set).
Status replay_odom_imu(const std::vector<OdomSample>& odom, ImuSource& imu,
                       const ReplayOptions& options, ReplayResult& result, std::string& error);

}  // namespace hm::fusion
