/// @file
/// Planar EKF fusing encoder odometry (predict) with gyro z rate, magnetometer or AHRS heading,
/// known-coordinate landmarks and absolute poses (updates). PX4 EKF2 style: the estimator owns
/// no clock and no I/O; callers push timestamped measurements and read the state back.
/// Every update is Joseph-form, Mahalanobis-gated and counted. Models: ekf_model.hpp.
/// All update_*() calls share one contract: time_s must lie within config.max_lag_s of
/// time_s() (the measurement is fused at the state time, retrodicted by the lag), variances must
/// be > 0 and values finite; they return Applied, Gated, Stale, Invalid (or Disabled for mag).
#pragma once

#include "hm/bridge/fusion/ekf_model.hpp"

#include <array>
#include <cstdint>

namespace hm::fusion {

/// Outcome of one filter call. These are expected results, not errors, so they are not
/// hm::Status: a gated or disabled measurement is normal operation and is only counted.
enum class Outcome : uint8_t {
  Applied = 0,   ///< the predict or update changed the state
  Gated = 1,     ///< rejected: Mahalanobis distance above the gate (state unchanged)
  Disabled = 2,  ///< the measurement kind is switched off in the config (state unchanged)
  Stale = 3,     ///< |state time - measurement time| above max_lag_s (state unchanged)
  Invalid = 4,   ///< non-finite input, non-positive variance or time not advancing (unchanged)
};

/// Measurement kinds, for counters.
enum class Meas : uint8_t { Gyro = 0, Mag = 1, Heading = 2, Landmark = 3, Pose = 4 };
constexpr int kMeasKinds = 5;

/// Tuning. Odometry noise is scaled by distance travelled and angle turned (wheel slip, scale
/// error, skid), so a robot at rest trusts its wheels (zero-velocity bias observability).
struct EkfConfig {
  double ds_var_per_m = 1e-4;            ///< m^2 per m travelled: slip along the track
  double ds_scale_var = 1e-4;            ///< (m/m)^2: per-step scale error, var(ds) / ds^2
  double ds_var_floor_m2 = 1e-12;        ///< m^2 per step, keeps P regular at rest
  double dtheta_var_per_m = 1e-3;        ///< rad^2 per m travelled: wheel mismatch, slip
  double dtheta_var_per_rad = 1e-3;      ///< rad^2 per rad turned: skid, track width error
  double dtheta_var_floor_rad2 = 1e-12;  ///< rad^2 per step, keeps P regular at rest
  double gyro_bias_rw_rad2_s3 = 1e-9;    ///< bias random walk: var growth, (rad/s)^2 per s
  double gate_chi2_1dof = 9.0;           ///< scalar gate (9 = 3 sigma, 0.27 % false rejects)
  double gate_chi2_3dof = 14.16;         ///< pose gate (chi-square 3 dof at 99.73 %)
  double max_lag_s = 0.5;                ///< largest |state time - measurement time|, s
  bool mag_enabled = false;              ///< magnetometer heading: off by default (indoors)
};

/// Counters per measurement kind (saturating at UINT32_MAX).
struct MeasCounters {
  uint32_t applied = 0;
  uint32_t gated = 0;
  uint32_t disabled = 0;
  uint32_t stale = 0;
  uint32_t invalid = 0;
};

/// The EKF, templated on the state dimension: use Ekf (fixed size 6, the structure of the motion
/// and scalar measurement Jacobians spelled out). The dense variants are benchmark baselines and
/// test references that run the same math with general matrix products: BasicEkf<6, true>
/// (fixed-size Eigen) and BasicEkf<Eigen::Dynamic> (Eigen::MatrixXd storage).
template <int N, bool kDense = (N == Eigen::Dynamic)>
class BasicEkf {
  static_assert(kDense || N == kStateSize, "the structured math is written for the 6-state filter");

 public:
  using Vec = StateVec<N>;
  using Mat = StateMat<N>;

  /// Filter at time 0, state zero, covariance diag(1 m^2, 1 m^2, 1 rad^2, 1, 1, 1e-4).
  explicit BasicEkf(const EkfConfig& config = EkfConfig());

  /// Restarts at time_s (s, finite) with state s0 (theta wrapped here) and covariance P0
  /// (symmetric positive semi-definite, 6x6). Clears the counters.
  void reset(double time_s, const Vec& s0, const Mat& P0);

  /// Predict from wheel odometry: the increment ds_m, dtheta_rad measured between the previous
  /// predict (or reset) and time_s. time_s must exceed time_s(). Returns Applied or Invalid.
  Outcome predict(double time_s, double ds_m, double dtheta_rad);

  /// Predict from the relative pose of the odometry frame between the previous predict (or
  /// reset) and time_s: displacement dx_m forward, dy_m left in the odometry's body frame at the
  /// start of the interval, heading change dtheta_rad (|dtheta_rad| < pi). The pose moves by
  /// exactly that relative pose (see relative_increment); the noise model is predict()'s with
  /// ds the displacement along the mid-interval heading. Same contract as predict().
  Outcome predict_relative(double time_s, double dx_m, double dy_m, double dtheta_rad);

  /// Predict with the gyro as the heading input, for a robot that moves: the heading turns by
  /// the gyro's mean rate gyro_z_rad_s over the interval less the bias state,
  /// theta' = theta + (gyro - b) dt and omega' = gyro - b, with the rate's noise variance
  /// gyro_var_rad2_s2 (of the mean, > 0). The wheels give only the displacement, as the relative
  /// pose (dx_m, dy_m, wheel_dtheta_rad) of predict_relative, placed at the gyro's heading (turned
  /// by half the difference of the two heading changes). Their heading is no evidence here,
  /// neither of the heading nor of the bias: hobby wheels are quantised to about a degree per
  /// count and drift systematically with every turn and metre, and a filter that took those
  /// errors for white noise would walk the heading and the bias with them. The bias keeps its
  /// value; its uncertainty flows into the heading (F(theta, b) = -dt), so that an update_gyro
  /// at rest corrects the heading for the bias error since. ds noise as predict(); same contract.
  Outcome predict_gyro(double time_s, double dx_m, double dy_m, double wheel_dtheta_rad,
                       double gyro_z_rad_s, double gyro_var_rad2_s2);

  /// Predict from the two wheel distance increments (m, signed) of a differential drive with
  /// track width track_m (> 0). Same contract as predict().
  Outcome predict_wheels(double time_s, double d_left_m, double d_right_m, double track_m);

  /// Gyro z rate (rad/s, counter-clockwise positive, bias included) sampled at time_s with
  /// noise variance var_rad2_s2 (> 0). Returns Applied, Gated, Stale or Invalid.
  Outcome update_gyro(double time_s, double gyro_z_rad_s, double var_rad2_s2);

  /// Magnetometer heading (rad, map frame, see mag_heading_rad) with variance var_rad2. Ignored
  /// (Disabled) unless config.mag_enabled; gated like every update.
  Outcome update_mag_heading(double time_s, double heading_rad, double var_rad2);

  /// Trusted absolute heading (AHRS yaw, rad, map frame) with variance var_rad2; always enabled.
  Outcome update_heading(double time_s, double heading_rad, double var_rad2);

  /// A landmark sensor at body offset (offset_x_m forward, offset_y_m left) sees a line whose
  /// world coordinate on axis is coordinate_m, with variance var_m2 (> 0).
  Outcome update_landmark(double time_s, Axis axis, double coordinate_m, double offset_x_m,
                          double offset_y_m, double var_m2);

  /// Absolute pose (x_m, y_m, theta_rad; map frame) with diagonal variances (m^2, m^2, rad^2).
  /// A GPS-like position without heading: pass a huge theta variance (e.g. 1e6).
  Outcome update_pose(double time_s, double x_m, double y_m, double theta_rad, double var_x_m2,
                      double var_y_m2, double var_theta_rad2);

  /// Absolute pose (map frame) with a full covariance cov (3x3 over x_m, y_m, theta_rad; symmetric
  /// positive definite), as a scan match gives it: a corridor's match is loose along the corridor
  /// only. gate_chi2 replaces config.gate_chi2_3dof (infinity: never gated, for a pose the caller
  /// has already validated, such as a loop closure's). Same contract as update_pose().
  Outcome update_pose_cov(double time_s, double x_m, double y_m, double theta_rad,
                          const Eigen::Matrix3d& cov, double gate_chi2);

  /// Starts the gyro bias state over at bias_rad_s with variance var_rad2_s2 (> 0) and no
  /// correlation with the rest of the state: for a bias the updates keep rejecting (a start-up
  /// offset outside the prior, a step). Returns Applied, or Invalid (state unchanged) for a
  /// non-finite bias or a variance that is not > 0.
  Outcome reset_bias(double bias_rad_s, double var_rad2_s2);

  const Vec& state() const { return s_; }               ///< [x_m, y_m, theta_rad, v, omega, bias]
  const Mat& covariance() const { return P_; }          ///< 6x6, SI units squared
  double time_s() const { return t_s_; }                ///< time of the last predict or reset, s
  double x_m() const { return s_(kX); }                 ///< map x, m
  double y_m() const { return s_(kY); }                 ///< map y, m
  double theta_rad() const { return s_(kTheta); }       ///< heading, rad, in [-pi, pi)
  double v_m_s() const { return s_(kV); }               ///< forward speed over the last interval
  double omega_rad_s() const { return s_(kOmega); }     ///< yaw rate over the last interval
  double gyro_bias_rad_s() const { return s_(kBias); }  ///< gyro z bias estimate
  double last_nis() const { return last_nis_; }         ///< NIS of the last gated or applied update
  /// Counters of one measurement kind since the last reset.
  const MeasCounters& counters(Meas kind) const { return counters_[static_cast<size_t>(kind)]; }
  const EkfConfig& config() const { return config_; }  ///< the tuning in use
  /// Replaces the tuning from the next call on (state, covariance and counters are kept).
  void set_config(const EkfConfig& config) { config_ = config; }

 private:
  template <int M>
  Outcome fuse(Meas kind, const Eigen::Matrix<double, M, 1>& innovation,
               const Eigen::Matrix<double, M, N>& H, const Eigen::Matrix<double, M, M>& R,
               double gate_chi2);
  Outcome propagate(double time_s, const OdomIncrement& u, double dtheta_var_rad2,
                    double dtheta_dbias_s);
  double odometry_dtheta_var_rad2(double ds_m, double dtheta_rad) const;
  Outcome scalar_update(Meas kind, double innovation, const RowVec<N>& H, double var);
  bool lag_ok(Meas kind, double time_s, double& lag_s);
  Outcome count(Meas kind, Outcome o);

  EkfConfig config_;
  Vec s_;
  Mat P_;
  double t_s_ = 0.0;
  double last_nis_ = 0.0;
  std::array<MeasCounters, kMeasKinds> counters_{};
};

using Ekf = BasicEkf<kStateSize>;  ///< the production filter: fixed-size 6-state EKF

/// Heading (rad, map frame, [-pi, pi)) from the horizontal magnetometer components in the body
/// frame (x forward, y left; any unit, hard-iron already removed) given the map-frame direction
/// of magnetic north north_rad. Returns NaN when both components are zero.
double mag_heading_rad(double mag_x, double mag_y, double north_rad);

}  // namespace hm::fusion
