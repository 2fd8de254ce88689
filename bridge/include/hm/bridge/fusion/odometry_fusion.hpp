/// @file
/// OdometryFusion: drives the EKF from the firmware's odometry and the IMU's gyro, PX4 EKF2 style:
/// timestamped setters in, state out, no bytes, no clock and no I/O.
///   sync_clock() / on_pong()  map the firmware's clock onto the bridge's (NTP-style from
///   Ping/Pong,
///                             bounded by the smallest Telemetry latency)
///   push_imu()                queues gyro samples (bridge clock; each the mean rate since the
///   last) on_odometry()             one odometry interval: the gyro over exactly that interval; at
///   rest
///                             (for certain) a bias update, moving the gyro turns the heading and
///                             the wheels give the displacement, without a gyro the wheels alone
///   on_firmware_pose_shifted() / on_board_reset()  keep the odometry baseline consistent when the
///                             firmware's pose jumps (a PoseCorrection applied) or restarts
#pragma once
#include <cstdint>
#include <deque>

#include "hm/bridge/fusion/ekf.hpp"
#include "hm/bridge/fusion/imu.hpp"
#include "hm/bridge/geometry/geometry.hpp"

namespace hm::fusion {

/// EkfConfig with the wheel heading noise of hobby-grade encoders and chassis. Their errors are
/// systematic (base width, wheel sizes), not white: with an IMU the wheels' heading is not
/// weighed against the gyro at all (on_odometry); these values matter when no IMU is fused.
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
  /// of one count (m). Thesis robot: 2.75 mm per count, 150 mm base. The firmware's heading is
  /// quantised to odom_quantum_rad: a fused-minus-firmware difference within it is quantisation.
  double odom_quantum_rad = 0.02;
  double odom_quantum_m = 0.0015;
};

/// What the firmware reported of its wheels with an odometry pose.
struct WheelReport {
  int32_t enc_left_counts = 0;  ///< cumulative encoder counts
  int32_t enc_right_counts = 0;
  bool motors_off = false;  ///< both commanded duties zero
};

/// The fused pose of one robot. Not thread-safe.
class OdometryFusion {
 public:
  explicit OdometryFusion(const OdometryFusionConfig& cfg = OdometryFusionConfig{});

  /// True when fw_time_ms (firmware clock, ms) is earlier than the last odometry's: the firmware
  /// restarted (call on_board_reset() before using it).
  bool clock_restarted(uint32_t fw_time_ms) const {
    return have_clock_ && fw_time_ms < last_fw_time_ms_;
  }
  /// Maps firmware time fw_time_ms of an odometry received at now_s (bridge clock, s) onto the
  /// bridge clock and returns it (s).
  double sync_clock(uint32_t fw_time_ms, double now_s);
  /// A Pong stamped fw_time_ms by the firmware answered a Ping sent at sent_s and arrived at
  /// now_s (bridge clock, s): a clock sample within half the round trip.
  void on_pong(uint32_t fw_time_ms, double sent_s, double now_s);
  /// Queues an IMU sample (bridge clock); it is used by the odometry interval that contains it.
  void push_imu(const ImuSample& s) { imu_.push_back(s); }
  /// One odometry: the firmware's pose fw (its frame, m and rad) and wheels at t_s (bridge clock,
  /// the value sync_clock() returned). The first call starts the filter at fw.
  void on_odometry(double t_s, const geo::Pose2& fw, const WheelReport& wheels);
  /// The firmware moved its own pose by (dx, dy, dtheta) (a PoseCorrection it acknowledged): the
  /// odometry baseline moves with it, so the shift is not taken for motion.
  void on_firmware_pose_shifted(double dx_m, double dy_m, double dtheta_rad);
  /// An absolute pose measurement: the robot was at pose (map frame, m and rad) at t_s (bridge
  /// clock, within the EKF's max_lag_s of its time), with covariance cov (3x3 over x, y, theta;
  /// symmetric positive definite), e.g. a scan match against the map. gated false fuses it
  /// without the Mahalanobis gate (a pose the caller validated, such as a loop closure's).
  /// Returns the EKF's outcome; Invalid before the first odometry.
  Outcome on_pose_measurement(double t_s, const geo::Pose2& pose, const Eigen::Matrix3d& cov,
                              bool gated = true);
  /// The firmware rebooted: clock, odometry baseline and drift start over (state kept).
  void on_board_reset();

  bool started() const { return started_; }
  /// Fused pose (zero before the first odometry).
  geo::Pose2 pose() const;
  /// Time of pose() (bridge clock, s; 0 before the first odometry).
  double time_s() const { return started_ ? ekf_.time_s() : 0.0; }
  const Ekf& ekf() const { return ekf_; }
  /// IMU samples consumed by odometry intervals (or dropped before the filter started).
  uint64_t imu_samples() const { return imu_samples_; }
  /// Odometry intervals whose gyro mean failed the gate.
  uint64_t gyro_gated_intervals() const { return gyro_gated_; }
  /// Odometry intervals fused as at rest (where the gyro bias is learnt; gated ones not counted).
  uint64_t rest_intervals() const { return rest_intervals_; }
  /// Heading error (rad, one sigma) the gyro bias's uncertainty builds up between rests: the time
  /// from the last applied rest update (or the filter's start) to now_s (bridge clock, s) times
  /// the bias's standard deviation. A rest (a zero-velocity update) learns the bias again and
  /// cuts it back. 0 before the first odometry and without gyro samples.
  double heading_drift_since_rest_rad(double now_s) const;
  /// Times the bias was started over after kBiasResetIntervals rest intervals in a row whose gyro
  /// mean the filter's gate rejected.
  uint64_t bias_resets() const { return bias_resets_; }
  /// Samples queued and not yet used.
  size_t imu_pending() const { return imu_.size(); }
  /// True when a queued sample is later than t_s (bridge clock, s).
  bool imu_queued_after(double t_s) const { return !imu_.empty() && imu_.back().time_s > t_s; }

 private:
  /// Prior of the gyro bias at start: an MPU-9250's zero-rate offset is specified to +-5 deg/s
  /// (0.087 rad/s), so one sigma of 0.05 rad/s; rests at start-up learn it within a second.
  static constexpr double kBiasPriorVar_rad2_s2 = 0.05 * 0.05;
  /// Gated rest intervals in a row (1 s at 10 Hz odometry) after which the bias starts over.
  static constexpr uint32_t kBiasResetIntervals = 10;
  /// Gyro samples of one odometry interval.
  struct GyroWindow {
    uint32_t n = 0;  ///< samples with a part of their period in the window
    double mean_rad_s = 0.0;
    double var_mean_rad2_s2 = 0.0;       ///< variance of the mean (samples' or configured noise)
    double rest_var_mean_rad2_s2 = 0.0;  ///< the same from the samples' own scatter (at rest)
  };
  GyroWindow take_gyro_until(double t_s, bool integrate);
  void predict(double t_s, const geo::Pose2& fw, const GyroWindow& gyro, bool quiet);
  geo::Pose2 drift_turned(const geo::Pose2& rel, double dt_s, const GyroWindow& gyro);

  OdometryFusionConfig cfg_;
  Ekf ekf_;
  bool started_ = false;
  bool have_baseline_ = false;
  geo::Pose2 fw_baseline_;  ///< firmware pose at the last predict (corrections applied)
  // clock
  bool have_clock_ = false;
  uint32_t last_fw_time_ms_ = 0;
  double latency_bound_s_ = 0.0;  ///< smallest (arrival - stamp) of this boot's odometry
  bool have_pong_clock_ = false;  ///< pong_* hold this boot's best Ping/Pong clock estimate
  double pong_offset_s_ = 0.0;    ///< bridge time - firmware time
  double pong_half_rtt_s_ = 0.0;  ///< its uncertainty: half the round trip
  double pong_at_s_ = 0.0;        ///< when it was taken
  // gyro
  std::deque<ImuSample> imu_;
  bool have_gyro_prev_ = false;  ///< gyro_prev_ holds the last IMU sample integrated
  ImuSample gyro_prev_;
  GyroWindow prev_gyro_;  ///< the previous interval's window
  // wheels and drift
  bool have_drift_ = false;    ///< fw_drift_rad_ is set (since the last (re)registration)
  double fw_drift_rad_ = 0.0;  ///< firmware heading drift: fused - firmware, less quantisation
  bool have_enc_ = false;      ///< last_wheels_ holds the previous odometry's wheels
  WheelReport last_wheels_;
  bool prev_quiet_ = false;  ///< the previous interval had no count and no drive
  uint64_t imu_samples_ = 0;
  uint64_t gyro_gated_ = 0;
  uint64_t rest_intervals_ = 0;
  double last_rest_s_ = 0.0;      ///< time of the last applied rest update (or of the start)
  double rest_noise_var_ = 0.0;   ///< gyro mean's variance at rest, mean over accepted rests
  uint32_t rest_noise_n_ = 0;     ///< rests in that mean (capped: it follows a slow change)
  uint32_t gated_run_ = 0;        ///< rest intervals gated in a row
  double gated_sum_rad_s_ = 0.0;  ///< their gyro means, summed
  double gated_var_sum_ = 0.0;    ///< their variances of the mean, summed
  uint64_t bias_resets_ = 0;
};

}  // namespace hm::fusion
