/// @file
/// Clock mapping, gyro windows and the predict/update sequence (odometry_fusion.hpp; rationale at
/// the end).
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
  if (!have_clock_) {
    clock_offset_s_ = now_s - fw_time_ms / 1000.0;
    have_clock_ = true;
  } else {
    clock_offset_s_ = std::min(clock_offset_s_, now_s - fw_time_ms / 1000.0);
  }
  last_fw_time_ms_ = fw_time_ms;
  return fw_time_ms / 1000.0 + clock_offset_s_;
}

void OdometryFusion::on_odometry(double t_s, const geo::Pose2& fw) {
  // The gyro samples of this odometry interval, before the predict: they tell whether the robot
  // turned while its encoders had not yet ticked.
  const GyroWindow gyro = take_gyro_until(t_s, started_);
  if (!started_) {
    Ekf::Vec s0;
    s0 << fw.x_m, fw.y_m, fw.theta_rad, 0.0, 0.0, 0.0;
    Ekf::Mat p0 = Ekf::Mat::Zero();
    p0.diagonal() << 1e-6, 1e-6, 1e-6, 1.0, 1.0, 1e-4;
    ekf_.reset(t_s, s0, p0);
    started_ = true;
  } else if (t_s > ekf_.time_s()) {
    double ds = 0.0;
    double dth = 0.0;
    if (have_baseline_) {
      const double dx = fw.x_m - fw_baseline_.x_m;
      const double dy = fw.y_m - fw_baseline_.y_m;
      dth = wrap_angle_rad(fw.theta_rad - fw_baseline_.theta_rad);
      const double mid = fw_baseline_.theta_rad + 0.5 * dth;
      ds = dx * std::cos(mid) + dy * std::sin(mid);
    }
    const bool wheels_still = ds == 0.0 && dth == 0.0;
    const bool gyro_still =
        gyro.n == 0 || std::fabs(gyro.mean_rad_s - ekf_.gyro_bias_rad_s()) < cfg_.still_gyro_rad_s;
    const bool moving = !(wheels_still && gyro_still);
    EkfConfig ec = cfg_.ekf;
    if (moving) {
      ec.ds_var_floor_m2 = std::max(ec.ds_var_floor_m2, cfg_.odom_quantum_m * cfg_.odom_quantum_m / 3.0);
      ec.dtheta_var_floor_rad2 =
          std::max(ec.dtheta_var_floor_rad2, cfg_.odom_quantum_rad * cfg_.odom_quantum_rad / 3.0);
    }
    ekf_.set_config(ec);
    ekf_.predict(t_s, ds, dth);
  }
  fw_baseline_ = fw;
  have_baseline_ = true;
  if (gyro.n > 0) {
    if (ekf_.update_gyro(ekf_.time_s(), gyro.mean_rad_s, gyro.var_mean_rad2_s2) == Outcome::Gated) ++gyro_gated_;
  }
}

void OdometryFusion::on_firmware_pose_shifted(double dx_m, double dy_m, double dtheta_rad) {
  fw_baseline_.x_m += dx_m;
  fw_baseline_.y_m += dy_m;
  fw_baseline_.theta_rad = wrap_angle_rad(fw_baseline_.theta_rad + dtheta_rad);
}

Outcome OdometryFusion::on_pose_measurement(double t_s, const geo::Pose2& pose, const Eigen::Matrix3d& cov,
                                            bool gated) {
  if (!started_) return Outcome::Invalid;
  const double gate = gated ? cfg_.ekf.gate_chi2_3dof : std::numeric_limits<double>::infinity();
  return ekf_.update_pose_cov(t_s, pose.x_m, pose.y_m, pose.theta_rad, cov, gate);
}

void OdometryFusion::on_board_reset() {
  have_baseline_ = false;
  have_clock_ = false;
}

OdometryFusion::GyroWindow OdometryFusion::take_gyro_until(double t_s, bool integrate) {
  GyroWindow w;
  const double start_s = ekf_.time_s();
  double integral_rad = 0.0;
  double sum_var = 0.0;
  while (!imu_.empty() && imu_.front().time_s <= t_s) {
    const ImuSample s = imu_.front();
    imu_.pop_front();
    ++imu_samples_;
    if (integrate && have_gyro_prev_ && s.time_s > gyro_prev_.time_s) {
      // Trapezoid from the previous sample, clipped to the window's start.
      const double a_s = std::max(gyro_prev_.time_s, start_s);
      if (s.time_s > a_s) {
        const double span = s.time_s - gyro_prev_.time_s;
        const double rate_a =
            gyro_prev_.gyro_z_rad_s + (s.gyro_z_rad_s - gyro_prev_.gyro_z_rad_s) * (a_s - gyro_prev_.time_s) / span;
        integral_rad += 0.5 * (rate_a + s.gyro_z_rad_s) * (s.time_s - a_s);
      }
      sum_var += s.gyro_var_rad2_s2 > 0.0 ? s.gyro_var_rad2_s2 : cfg_.gyro_var_rad2_s2;
      ++w.n;
    }
    gyro_prev_ = s;
    have_gyro_prev_ = true;
  }
  if (w.n > 0 && t_s > start_s) {
    // Hold the last sample to the end of the window (at most one sample period).
    const double a_s = std::max(gyro_prev_.time_s, start_s);
    if (t_s > a_s) integral_rad += gyro_prev_.gyro_z_rad_s * (t_s - a_s);
    w.mean_rad_s = integral_rad / (t_s - start_s);
    w.var_mean_rad2_s2 = sum_var / (static_cast<double>(w.n) * w.n);
  } else {
    w.n = 0;
  }
  return w;
}

}  // namespace hm::fusion

// Rationale
// - Odometry comes from the firmware's pose, not raw encoder counts: the bridge then needs no
//   wheel geometry, and a pose correction only shifts that pose (on_firmware_pose_shifted).
// - Clock: the EKF runs in the bridge's clock, so IMU samples stamped by the caller fuse directly.
//   The firmware clock is mapped onto it by the smallest latency seen: a frame queued behind map
//   traffic arrives late, none arrives early (both clocks are crystals; their drift is far below
//   the latencies).
// - Gyro: the motion model sets omega to the odometry interval's average rate, so the gyro is
//   fused as one measurement per interval: its rate integrated over exactly (filter time, t_s]
//   (trapezoids between samples, the last sample held to t_s) divided by the interval, with the
//   variance of a mean of the samples. Fusing each 200 Hz sample against that average would gate
//   every sample taken while the robot accelerates; a plain mean of the samples that fall in the
//   window is off by a sample's worth of turn whenever the window holds one sample more or less.
// - Encoders are quantised: "no count" means "less than a count", so an interval only counts as
//   at rest (the tiny odometry floor that makes the gyro bias observable) when the wheels did not
//   tick and the gyro, less its estimated bias, shows no turn either.
