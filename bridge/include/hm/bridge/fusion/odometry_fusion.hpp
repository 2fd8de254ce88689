/// @file
/// OdometryFusion: drives the EKF from the firmware's odometry and the IMU's gyro, PX4 EKF2 style:
/// timestamped setters in, state out, no bytes, no clock and no I/O.
///   sync_clock()   maps the firmware's clock onto the bridge's (offset = smallest latency seen)
///   push_imu()     queues gyro samples (bridge clock)
///   on_odometry()  one odometry interval: the queued gyro integrated over exactly that interval,
///                  an EKF predict from the wheels' increment, then one gyro update
///   on_firmware_pose_shifted() / on_board_reset()  keep the odometry baseline consistent when the
///                  firmware's pose jumps (a PoseCorrection applied) or restarts (a reset)
#pragma once
#include <cstdint>
#include <deque>

#include "hm/bridge/fusion/ekf.hpp"
#include "hm/bridge/fusion/imu.hpp"
#include "hm/bridge/geometry/geometry.hpp"

namespace hm::fusion {

/// EkfConfig with the wheel heading noise of hobby-grade encoders and chassis.
/// The wheels' heading noise is set high on purpose: their errors are systematic (base width,
/// wheel sizes), not white, and a filter that half-trusted them would push every turn's scale
/// error into the gyro bias. With these values the gyro carries the heading while moving and the
/// bias is learnt when the robot stands still.
inline EkfConfig bridge_ekf_defaults() {
  EkfConfig c;
  c.dtheta_var_per_m = 5e-2;       // rad^2 per m: encoder quantisation, wheel mismatch
  c.dtheta_var_per_rad = 4e-2;     // rad^2 per rad turned: skid, base-width error
  c.gyro_bias_rw_rad2_s3 = 4e-10;  // MPU-9250 class bias wander
  return c;
}

/// Tuning of an OdometryFusion.
struct OdometryFusionConfig {
  EkfConfig ekf = bridge_ekf_defaults();
  double gyro_var_rad2_s2 = 4e-4;  ///< used when an IMU sample carries no variance
  /// Odometry quantum: heading change of one encoder count on one wheel (rad) and the axle travel
  /// of one count (m). Thesis robot: 2.75 mm per count, 150 mm base.
  double odom_quantum_rad = 0.02;
  double odom_quantum_m = 0.0015;
  /// Gyro rate (rad/s, less the estimated bias) below which an interval without encoder counts is
  /// taken as at rest.
  double still_gyro_rad_s = 0.03;
};

/// The fused pose of one robot. Not thread-safe.
class OdometryFusion {
 public:
  explicit OdometryFusion(const OdometryFusionConfig& cfg = OdometryFusionConfig{});

  /// True when fw_time_ms (firmware clock, ms) is earlier than the last odometry's: the firmware
  /// restarted (call on_board_reset() before using it).
  bool clock_restarted(uint32_t fw_time_ms) const { return have_clock_ && fw_time_ms < last_fw_time_ms_; }
  /// Maps firmware time fw_time_ms, received at now_s (bridge clock, s), onto the bridge clock and
  /// returns it (s). The offset is the smallest latency seen since the last reset.
  double sync_clock(uint32_t fw_time_ms, double now_s);
  /// Queues an IMU sample (bridge clock); it is used by the odometry interval that contains it.
  void push_imu(const ImuSample& s) { imu_.push_back(s); }
  /// One odometry: the firmware's pose fw (its frame, m and rad) at t_s (bridge clock, the value
  /// sync_clock() returned). The first call starts the filter at fw; later ones predict over
  /// (filter time, t_s] and fuse the gyro of that interval.
  void on_odometry(double t_s, const geo::Pose2& fw);
  /// The firmware moved its own pose by (dx, dy, dtheta) (a PoseCorrection it acknowledged): the
  /// odometry baseline moves with it, so the shift is not taken for motion.
  void on_firmware_pose_shifted(double dx_m, double dy_m, double dtheta_rad);
  /// An absolute pose measurement: the robot was at pose (map frame, m and rad) at t_s (bridge
  /// clock, within the EKF's max_lag_s of its time), with covariance cov (3x3 over x, y, theta;
  /// symmetric positive definite), e.g. a scan match against the map. gated false fuses it
  /// without the Mahalanobis gate (a pose the caller validated, such as a loop closure's).
  /// Returns the EKF's outcome; Invalid before the first odometry.
  Outcome on_pose_measurement(double t_s, const geo::Pose2& pose, const Eigen::Matrix3d& cov, bool gated = true);
  /// The firmware rebooted: the clock offset and the odometry baseline start over (state kept).
  void on_board_reset();

  bool started() const { return started_; }
  /// Fused pose (zero before the first odometry).
  geo::Pose2 pose() const;
  const Ekf& ekf() const { return ekf_; }
  /// IMU samples consumed by odometry intervals (or dropped before the filter started).
  uint64_t imu_samples() const { return imu_samples_; }
  /// Odometry intervals whose gyro mean failed the gate.
  uint64_t gyro_gated_intervals() const { return gyro_gated_; }
  /// Samples queued and not yet used.
  size_t imu_pending() const { return imu_.size(); }
  /// True when a queued sample is later than t_s (bridge clock, s).
  bool imu_queued_after(double t_s) const { return !imu_.empty() && imu_.back().time_s > t_s; }

 private:
  /// Gyro samples of one odometry interval.
  struct GyroWindow {
    uint32_t n = 0;
    double mean_rad_s = 0.0;
    double var_mean_rad2_s2 = 0.0;  ///< variance of the mean
  };
  GyroWindow take_gyro_until(double t_s, bool integrate);

  OdometryFusionConfig cfg_;
  Ekf ekf_;
  bool started_ = false;
  bool have_baseline_ = false;
  geo::Pose2 fw_baseline_;  ///< firmware pose at the last predict (corrections applied)
  bool have_clock_ = false;
  uint32_t last_fw_time_ms_ = 0;
  double clock_offset_s_ = 0.0;  ///< bridge time - firmware time
  std::deque<ImuSample> imu_;
  bool have_gyro_prev_ = false;  ///< gyro_prev_ holds the last IMU sample integrated
  ImuSample gyro_prev_;
  uint64_t imu_samples_ = 0;
  uint64_t gyro_gated_ = 0;
};

}  // namespace hm::fusion
