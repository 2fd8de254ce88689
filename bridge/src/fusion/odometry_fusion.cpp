/// @file
/// Clock mapping, gyro windows, rest detection and the predict/update sequence
/// (odometry_fusion.hpp; rationale at the end).
#include "hm/bridge/fusion/odometry_fusion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hm::fusion {

OdometryFusion::OdometryFusion(const OdometryFusionConfig& cfg) : cfg_(cfg), ekf_(cfg.ekf) {}

geo::Pose2 OdometryFusion::pose() const {
  if (!started_) return geo::Pose2{};
  return geo::Pose2{ekf_.x_m(), ekf_.y_m(), ekf_.theta_rad()};
}

double OdometryFusion::sync_clock(uint32_t fw_time_ms, double now_s) {
  // No odometry arrives before its pose was taken: the smallest latency seen bounds the offset.
  // It is the offset itself only if the pose were sent and carried in no time; it is not, so the
  // offset comes from the Ping/Pong clock exchange once there is one (on_pong).
  const double latency_s = now_s - fw_time_ms / 1000.0;
  latency_bound_s_ = have_clock_ ? std::min(latency_bound_s_, latency_s) : latency_s;
  have_clock_ = true;
  last_fw_time_ms_ = fw_time_ms;
  const double offset_s =
      have_pong_clock_ ? std::min(pong_offset_s_, latency_bound_s_) : latency_bound_s_;
  return fw_time_ms / 1000.0 + offset_s;
}

void OdometryFusion::on_pong(uint32_t fw_time_ms, double sent_s, double now_s) {
  // NTP's estimate: the firmware read its clock between the Ping's sending and the Pong's
  // arrival, so offset = midpoint - firmware time, within half the round trip. A round trip
  // delayed by map traffic is wider and loses against a tighter one; a kept estimate ages by the
  // drift two crystals may have (100 ppm each), so that a drifting clock is followed.
  constexpr double kDrift_s_per_s = 2e-4;
  const double half_rtt_s = 0.5 * (now_s - sent_s);
  if (!(half_rtt_s >= 0.0)) return;
  const double aged_s = pong_half_rtt_s_ + kDrift_s_per_s * (now_s - pong_at_s_);
  if (have_pong_clock_ && half_rtt_s > aged_s) return;
  pong_offset_s_ = 0.5 * (sent_s + now_s) - fw_time_ms / 1000.0;
  pong_half_rtt_s_ = half_rtt_s;
  pong_at_s_ = now_s;
  have_pong_clock_ = true;
}

void OdometryFusion::on_odometry(double t_s, const geo::Pose2& fw, const WheelReport& wheels) {
  // The gyro samples of this odometry interval, before the predict: they tell whether the robot
  // turned while its encoders had not yet ticked.
  const GyroWindow gyro = take_gyro_until(t_s, started_);
  // No encoder count and no drive (this odometry and the previous one report zero duty) over the
  // whole interval: the wheels moved less than a count, and only by coasting.
  const bool quiet = have_enc_ && wheels.enc_left_counts == last_wheels_.enc_left_counts &&
                     wheels.enc_right_counts == last_wheels_.enc_right_counts &&
                     wheels.motors_off && last_wheels_.motors_off;
  if (!started_) {
    Ekf::Vec s0;
    s0 << fw.x_m, fw.y_m, fw.theta_rad, 0.0, 0.0, 0.0;
    Ekf::Mat p0 = Ekf::Mat::Zero();
    p0.diagonal() << 1e-6, 1e-6, 1e-6, 1.0, 1.0, kBiasPriorVar_rad2_s2;
    ekf_.reset(t_s, s0, p0);
    started_ = true;
    last_rest_s_ = t_s;
  } else if (t_s > ekf_.time_s()) {
    predict(t_s, fw, gyro, quiet);
  }
  fw_baseline_ = fw;
  have_baseline_ = true;
  last_wheels_ = wheels;
  have_enc_ = true;
  prev_quiet_ = quiet;
  prev_gyro_ = gyro;
}

void OdometryFusion::predict(double t_s, const geo::Pose2& fw, const GyroWindow& gyro, bool quiet) {
  // The firmware's own motion over the interval, as the relative pose of its frame: composed
  // exactly, the filter reproduces the firmware's integration (its sub-step curvature changes and
  // the millimetre rounding of every reported pose telescope instead of adding up).
  geo::Pose2 rel{};
  if (have_baseline_) rel = geo::relative(fw_baseline_, fw);
  const bool pose_still = rel.x_m == 0.0 && rel.y_m == 0.0 && rel.theta_rad == 0.0;
  // At rest (a zero-velocity update that makes the gyro bias observable) only when the robot stood
  // still for certain: this interval and the previous one quiet, and the gyro's mean rate the same
  // in both within their noise (a coasting robot's rate decays; a robot at rest shows its bias
  // twice; three samples at least, for their scatter). Any other interval, count-free ones
  // included, may hide up to a count of motion: its wheels only bound the motion, and the gyro
  // carries the heading.
  // The means are compared with the gyro's noise at rest learnt from accepted rests, not with
  // their own scatter (see the rationale, heading drift).
  bool at_rest = false;
  if (quiet && pose_still && prev_quiet_ && gyro.n >= 3 && prev_gyro_.n >= 3) {
    const double diff = gyro.mean_rad_s - prev_gyro_.mean_rad_s;
    double var_cur = gyro.rest_var_mean_rad2_s2;
    double var_prev = prev_gyro_.rest_var_mean_rad2_s2;
    if (rest_noise_n_ > 0) {
      var_cur = std::min(var_cur, rest_noise_var_);
      var_prev = std::min(var_prev, rest_noise_var_);
    }
    at_rest = diff * diff <= cfg_.ekf.gate_chi2_1dof * (var_cur + var_prev);
  }
  EkfConfig ec = cfg_.ekf;
  if (!at_rest) {
    ec.ds_var_floor_m2 =
        std::max(ec.ds_var_floor_m2, cfg_.odom_quantum_m * cfg_.odom_quantum_m / 3.0);
    ec.dtheta_var_floor_rad2 =
        std::max(ec.dtheta_var_floor_rad2, cfg_.odom_quantum_rad * cfg_.odom_quantum_rad / 3.0);
  }
  ekf_.set_config(ec);
  if (at_rest) {
    // The wheels say "no motion" (for certain, see above) and the gyro measures its bias, with
    // the noise its own samples show.
    ekf_.predict_relative(t_s, rel.x_m, rel.y_m, rel.theta_rad);
    if (ekf_.update_gyro(t_s, gyro.mean_rad_s, gyro.rest_var_mean_rad2_s2) == Outcome::Gated) {
      // Gated again and again at rest: the bias estimate is wrong, not the gyro (rationale).
      ++gyro_gated_;
      gated_sum_rad_s_ += gyro.mean_rad_s;
      gated_var_sum_ += gyro.rest_var_mean_rad2_s2;
      if (++gated_run_ >= kBiasResetIntervals) {
        const double n = static_cast<double>(gated_run_);
        ekf_.reset_bias(gated_sum_rad_s_ / n, std::max(gated_var_sum_ / (n * n), 1e-12));
        ++bias_resets_;
        gated_run_ = 0;
        gated_sum_rad_s_ = 0.0;
        gated_var_sum_ = 0.0;
        last_rest_s_ = t_s;
      }
    } else {
      last_rest_s_ = t_s;
      ++rest_intervals_;
      gated_run_ = 0;
      gated_sum_rad_s_ = 0.0;
      gated_var_sum_ = 0.0;
      // The reference: the mean of the accepted rests' variances (the last 50 weigh most).
      rest_noise_n_ = std::min<uint32_t>(rest_noise_n_ + 1, 50);
      rest_noise_var_ += (gyro.rest_var_mean_rad2_s2 - rest_noise_var_) / rest_noise_n_;
    }
  } else if (gyro.n > 0) {
    // Moving (or maybe moving): the gyro turns the heading, the wheels give the displacement.
    const geo::Pose2 d = drift_turned(rel, t_s - ekf_.time_s(), gyro);
    ekf_.predict_gyro(t_s, d.x_m, d.y_m, rel.theta_rad, gyro.mean_rad_s, gyro.var_mean_rad2_s2);
  } else {
    ekf_.predict_relative(t_s, rel.x_m, rel.y_m, rel.theta_rad);  // no IMU: wheels only
  }
}

geo::Pose2 OdometryFusion::drift_turned(const geo::Pose2& rel, double dt_s,
                                        const GyroWindow& gyro) {
  // predict_gyro lays the firmware's displacement out at the fused heading, i.e. turns it by the
  // fused-minus-firmware heading difference over the interval, c. Part of c is the firmware's
  // quantisation (less than a count, odom_quantum_rad, flickering as the wheels tick), which the
  // firmware's own 100 Hz integration has already averaged out of its displacement: turned by it,
  // the displacements would take the flicker back as a random walk. So they are turned by the
  // firmware's heading drift instead: c, moved only when it leaves the band of one quantum around
  // the drift (a play operator). With perfect wheels the drift stays zero and the fused position
  // is the firmware's; wheels that drift push it out of the band, and the gyro's heading takes
  // over within a quantum.
  if (!have_baseline_) return rel;  // no motion known (first odometry after a board reset)
  const double c_mid =
      wrap_angle_rad(ekf_.theta_rad() - fw_baseline_.theta_rad +
                     0.5 * ((gyro.mean_rad_s - ekf_.gyro_bias_rad_s()) * dt_s - rel.theta_rad));
  if (!have_drift_) {  // (re)registered: no drift yet
    fw_drift_rad_ = c_mid;
    have_drift_ = true;
  }
  const double off = wrap_angle_rad(c_mid - fw_drift_rad_);
  const double q = cfg_.odom_quantum_rad;
  if (off > q) fw_drift_rad_ = wrap_angle_rad(c_mid - q);
  if (off < -q) fw_drift_rad_ = wrap_angle_rad(c_mid + q);
  const double turn = wrap_angle_rad(fw_drift_rad_ - c_mid);
  const double c = std::cos(turn);
  const double s = std::sin(turn);
  return geo::Pose2{c * rel.x_m - s * rel.y_m, s * rel.x_m + c * rel.y_m, rel.theta_rad};
}

void OdometryFusion::on_firmware_pose_shifted(double dx_m, double dy_m, double dtheta_rad) {
  fw_baseline_.x_m += dx_m;
  fw_baseline_.y_m += dy_m;
  fw_baseline_.theta_rad = wrap_angle_rad(fw_baseline_.theta_rad + dtheta_rad);
  fw_drift_rad_ = wrap_angle_rad(fw_drift_rad_ - dtheta_rad);
}

Outcome OdometryFusion::on_pose_measurement(double t_s, const geo::Pose2& pose,
                                            const Eigen::Matrix3d& cov, bool gated) {
  if (!started_) return Outcome::Invalid;
  const double gate = gated ? cfg_.ekf.gate_chi2_3dof : std::numeric_limits<double>::infinity();
  return ekf_.update_pose_cov(t_s, pose.x_m, pose.y_m, pose.theta_rad, cov, gate);
}

double OdometryFusion::heading_drift_since_rest_rad(double now_s) const {
  if (!started_ || imu_samples_ == 0) return 0.0;
  const double since_s = std::max(0.0, now_s - last_rest_s_);
  return since_s * std::sqrt(std::max(0.0, ekf_.covariance()(kBias, kBias)));
}

void OdometryFusion::on_board_reset() {
  have_baseline_ = false;
  have_clock_ = false;
  have_pong_clock_ = false;
  have_drift_ = false;
  have_enc_ = false;
  prev_quiet_ = false;
}

OdometryFusion::GyroWindow OdometryFusion::take_gyro_until(double t_s, bool integrate) {
  GyroWindow w;
  const double start_s = ekf_.time_s();
  double integral_rad = 0.0;
  double var_sum = 0.0;  // sum of (share of the window)^2 * sample variance
  double share_sq_sum = 0.0;
  const double span_s = t_s - start_s;
  auto add = [&](const ImuSample& s, double from_s, double to_s) {
    if (!(to_s > from_s) || !(span_s > 0.0)) return;
    const double share = (to_s - from_s) / span_s;
    integral_rad += s.gyro_z_rad_s * (to_s - from_s);
    var_sum +=
        share * share * (s.gyro_var_rad2_s2 > 0.0 ? s.gyro_var_rad2_s2 : cfg_.gyro_var_rad2_s2);
    share_sq_sum += share * share;
    ++w.n;
  };
  // Per-sample noise from successive differences of the samples inside the window: a smooth
  // change of the rate hardly shows in them, white noise does (twice its variance).
  double diff_sq_sum = 0.0;
  uint32_t diffs = 0;
  bool have_inner_prev = false;
  double inner_prev_rad_s = 0.0;
  bool tail_done = false;
  while (!imu_.empty()) {
    const ImuSample s = imu_.front();
    if (s.time_s > t_s) {
      // The window's tail lies in this (next) sample's period: its part goes to this window.
      if (integrate && have_gyro_prev_) {
        add(s, std::max(gyro_prev_.time_s, start_s), t_s);
        tail_done = true;
      }
      break;
    }
    imu_.pop_front();
    ++imu_samples_;
    if (integrate && have_gyro_prev_) {
      add(s, std::max(gyro_prev_.time_s, start_s), s.time_s);
      if (gyro_prev_.time_s >= start_s) {  // a whole sample period inside the window
        if (have_inner_prev) {
          diff_sq_sum += (s.gyro_z_rad_s - inner_prev_rad_s) * (s.gyro_z_rad_s - inner_prev_rad_s);
          ++diffs;
        }
        have_inner_prev = true;
        inner_prev_rad_s = s.gyro_z_rad_s;
      }
    }
    gyro_prev_ = s;
    have_gyro_prev_ = true;
  }
  if (integrate && have_gyro_prev_ && !tail_done) {
    add(gyro_prev_, std::max(gyro_prev_.time_s, start_s), t_s);  // next sample not here yet
  }
  if (w.n > 0 && span_s > 0.0) {
    w.mean_rad_s = integral_rad / span_s;
    w.var_mean_rad2_s2 = var_sum;
    // Noise of the mean at rest: the samples' own scatter (floored for a noise-free source); a
    // sample that carries its variance is trusted instead. Too few samples: the configured one.
    constexpr double kRestVarFloor_rad2_s2 = 1e-12;
    const bool given = gyro_prev_.gyro_var_rad2_s2 > 0.0;
    w.rest_var_mean_rad2_s2 =
        given || diffs < 2
            ? var_sum
            : std::max(kRestVarFloor_rad2_s2, 0.5 * diff_sq_sum / diffs * share_sq_sum);
  } else {
    w.n = 0;
  }
  return w;
}

}  // namespace hm::fusion

// Rationale
// - Odometry comes from the firmware's pose, not raw encoder counts: the bridge then needs no
//   wheel geometry, and a pose correction only shifts that pose (on_firmware_pose_shifted). The
//   firmware shifts by the correction minus the pose as its Telemetry reported it (whole mm and
//   bam16), so the bridge knows the shift exactly.
// - Clock: the EKF runs in the bridge's clock, so IMU samples stamped by the caller fuse directly.
//   The firmware clock is mapped onto it by an NTP-style estimate from Ping/Pong (the Pong carries
//   the firmware's clock); the smallest odometry latency only bounds it: it is the offset plus the
//   time from sensing to the end of the frame on the wire (11 ms in the simulator), and that much
//   misalignment between odometry intervals and gyro windows showed at every start and stop.
// - Gyro: a sample is the mean rate over its own period, from the previous sample to its stamp
//   (the simulated MPU-9250 reports the mean since its last sample; a real one's low-pass filter
//   delays its output by about that much), so each sample adds its rate times the part of its
//   period inside the window; the window's tail uses the next sample when it is queued already
//   (its remaining part goes to the next window), else the last rate is held. Consecutive windows
//   add up to the integral over their union. Trapezoids between stamps lag by half a sample.
// - Noise-free inputs used to end metres off (issue 13). Causes, by weight: (1) every interval
//   without an encoder count and with a small gyro rate was fused as at rest with a 1e-12 rad^2
//   floor, so a coasting or creeping robot's rotation became bias at a gain near 1; a rest update
//   now needs two quiet intervals (no count, motors off) with the same gyro mean within its noise.
//   (2) While moving, the wheels' heading increments were weighed against the gyro as white noise,
//   though their errors are quantisation and systematic scale; the gyro is now the heading input
//   (predict_gyro) and the wheels give the displacement. (3) The clock offset (above). (4) The
//   gyro integration (above). (5) The firmware's motion was reduced to a distance along the
//   mid-interval heading, dropping its lateral part; it is now composed exactly. (6) The firmware's
//   motion was turned by the sampled fused-minus-firmware heading difference, whose quantisation
//   flicker the firmware had averaged out (drift_turned). (7) Pose corrections (above, and the
//   heading dead band in link/pose_corrections.cpp).
// - Heading drift with real gyros (issue 13, second part): the bias wanders (random walk) and a
//   rest is the only time it shows, so the heading error grows with the time since the last rest
//   times the bias's uncertainty (heading_drift_since_rest_rad); the bridge stops the robot for a
//   rest when that passes its budget (BridgeConfig::rest_heading_budget_rad). Three things made the
//   rests themselves trustworthy: the two quiet intervals' means are compared with the gyro's noise
//   at rest learnt from accepted rests, not with their own scatter, which a rocking or coasting
//   robot inflates as much as it moves the mean; the bias prior is the MPU-9250's zero-rate
//   tolerance (+-5 deg/s) instead of 0.01 rad/s, which a real offset can exceed; and a bias the
//   gate keeps rejecting at rest for a second starts over from the rest's mean (a 3.5 sigma offset
//   had made every rest of a run gated and the pose metres off).
