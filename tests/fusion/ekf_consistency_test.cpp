// Filter consistency (NEES over Monte-Carlo simulated drives) and heading accuracy with the
// gyro-bias state versus pure odometry on a drive with systematic wheel errors. The simulated
// drives below are independent of the filter: they integrate their own true motion and sensor
// errors and measure the filter against the true state. The 95 % bounds come from the
// Wilson-Hilferty approximation of the chi-square quantile (0.1 % accurate at 300 dof).
#include "hm/bridge/fusion/ekf.hpp"

#include <gtest/gtest.h>
#include <Eigen/Cholesky>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace hm::fusion {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 0.02;  // 50 Hz odometry and gyro

/// One commanded segment: body speed and yaw rate held for a duration.
struct Segment {
  double v_m_s;
  double omega_rad_s;
  double duration_s;
};

/// A square drive: rest, then `loops` squares of `side_m` with in-place 90 degree turns and a
/// stop at each corner.
std::vector<Segment> square_drive(int loops, double side_m, double rest_s) {
  std::vector<Segment> segs{{0.0, 0.0, rest_s}};
  for (int l = 0; l < loops; ++l) {
    for (int side = 0; side < 4; ++side) {
      segs.push_back({0.3, 0.0, side_m / 0.3});
      segs.push_back({0.0, 0.0, 2.0});
      segs.push_back({0.0, 0.5, (kPi / 2.0) / 0.5});
      segs.push_back({0.0, 0.0, 1.0});
    }
  }
  return segs;
}

/// Wilson-Hilferty approximation of the chi-square quantile for k dof at standard normal z.
double chi2_quantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

/// Noise of the simulated robot; in the NEES test it equals the filter's model exactly.
struct SimNoise {
  double ds_var_per_m, ds_scale_var, ds_floor_m2;
  double dth_var_per_m, dth_var_per_rad, dth_floor_rad2;
  double gyro_var_rad2_s2, bias_rw_rad2_s3, bias0_sigma_rad_s;
};

EkfConfig config_from(const SimNoise& n) {
  EkfConfig c;
  c.ds_var_per_m = n.ds_var_per_m;
  c.ds_scale_var = n.ds_scale_var;
  c.ds_var_floor_m2 = n.ds_floor_m2;
  c.dtheta_var_per_m = n.dth_var_per_m;
  c.dtheta_var_per_rad = n.dth_var_per_rad;
  c.dtheta_var_floor_rad2 = n.dth_floor_rad2;
  c.gyro_bias_rw_rad2_s3 = n.bias_rw_rad2_s3;
  c.gate_chi2_1dof = 1e9;  // consistency is measured on every update, no gating
  return c;
}

TEST(EkfConsistency, NeesWithinChiSquareBoundsOverMonteCarloDrives) {
  const SimNoise n{1e-4, 1e-4, 1e-10, 1e-3, 1e-3, 1e-10, 1e-4, 1e-8, 0.01};
  const std::vector<Segment> drive = square_drive(1, 2.0, 5.0);
  constexpr int kRuns = 50;
  std::vector<double> nees_sum;  // per sample (every 10th step), summed over runs
  std::mt19937 rng(2024);
  std::normal_distribution<double> g(0.0, 1.0);

  for (int run = 0; run < kRuns; ++run) {
    // True pose and bias; the filter starts from a draw of its own prior around them.
    double x = 0.0, y = 0.0, th = 0.3, bias = n.bias0_sigma_rad_s * g(rng);
    Ekf::Mat P0 = Ekf::Mat::Zero();
    P0.diagonal() << 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, n.bias0_sigma_rad_s * n.bias0_sigma_rad_s;
    const Ekf::Mat L = P0.llt().matrixL();
    Ekf::Vec truth0;
    truth0 << x, y, th, 0.0, 0.0, bias;
    Ekf::Vec noise;
    for (int i = 0; i < 6; ++i) noise(i) = g(rng);
    Ekf ekf(config_from(n));
    ekf.reset(0.0, truth0 + L * noise, P0);
    double t = 0.0;
    size_t step = 0;
    for (const Segment& seg : drive) {
      const int steps = static_cast<int>(std::lround(seg.duration_s / kDt));
      for (int k = 0; k < steps; ++k, ++step) {
        // The encoders report the commanded increment; the true motion differs from it by
        // the slip and scale noise, drawn with the variance the filter assigns to that report.
        const double ds_meas = seg.v_m_s * kDt;
        const double dth_meas = seg.omega_rad_s * kDt;
        const double var_ds = n.ds_floor_m2 + n.ds_var_per_m * std::fabs(ds_meas) +
                              n.ds_scale_var * ds_meas * ds_meas;
        const double var_dth = n.dth_floor_rad2 + n.dth_var_per_m * std::fabs(ds_meas) +
                               n.dth_var_per_rad * std::fabs(dth_meas);
        const double ds = ds_meas + std::sqrt(var_ds) * g(rng);
        const double dth = dth_meas + std::sqrt(var_dth) * g(rng);
        const double mid = th + 0.5 * dth;
        x += ds * std::cos(mid);
        y += ds * std::sin(mid);
        th += dth;
        bias += std::sqrt(n.bias_rw_rad2_s3 * kDt) * g(rng);
        t += kDt;
        ekf.predict(t, ds_meas, dth_meas);
        ekf.update_gyro(t, dth / kDt + bias + std::sqrt(n.gyro_var_rad2_s2) * g(rng),
                        n.gyro_var_rad2_s2);
        if (step % 10 != 9) continue;  // NEES every 10th step keeps the Debug run short
        Ekf::Vec truth;
        truth << x, y, th, ds / kDt, dth / kDt, bias;
        Ekf::Vec e = ekf.state() - truth;
        e(kTheta) = wrap_angle_rad(e(kTheta));
        const double nees = e.dot(ekf.covariance().ldlt().solve(e));
        const size_t slot = step / 10;
        if (nees_sum.size() <= slot) nees_sum.resize(slot + 1, 0.0);
        nees_sum[slot] += nees;
      }
    }
  }
  const double lo = chi2_quantile(6.0 * kRuns, -1.959964) / kRuns;
  const double hi = chi2_quantile(6.0 * kRuns, 1.959964) / kRuns;
  // Checkpoints once per second (every 5th slot of 10 steps) give the in-bounds fraction.
  int inside = 0, checkpoints = 0;
  double mean = 0.0;
  for (size_t k = 0; k < nees_sum.size(); ++k) {
    const double anees = nees_sum[k] / kRuns;
    mean += anees;
    if (k % 5 == 4) {
      ++checkpoints;
      if (anees >= lo && anees <= hi) ++inside;
    }
  }
  mean /= static_cast<double>(nees_sum.size());
  const double final_anees = nees_sum.back() / kRuns;
  std::printf(
      "[ NEES ] %d runs x %zu samples (every 10th step); 95%% interval of the "
      "average NEES [%.3f, %.3f]\n",
      kRuns, nees_sum.size(), lo, hi);
  std::printf("[ NEES ] time-averaged %.3f, final %.3f, checkpoints inside %d/%d\n", mean,
              final_anees, inside, checkpoints);
  EXPECT_GE(mean, lo);
  EXPECT_LE(mean, hi);
  EXPECT_GE(final_anees, lo);
  EXPECT_LE(final_anees, hi);
  EXPECT_GE(inside, static_cast<int>(0.85 * checkpoints));
}

/// Heading errors of one run of the systematic-error drive.
struct HeadingErrors {
  double rms_rad = 0.0;
  double final_rad = 0.0;
  double final_pos_m = 0.0;
};

/// Drives the square path with a differential-drive robot whose real wheels differ from the
/// odometry's model (right wheel 1 % larger, track 2 % wider than assumed) and a biased gyro.
/// mode 0: pure odometry; 1: odometry + gyro with the bias state; 2: odometry + gyro with the
/// bias state frozen at zero.
HeadingErrors run_systematic(int mode, unsigned seed) {
  constexpr double kTrackModel_m = 0.30;
  constexpr double kTrackTrue_m = 0.306;
  constexpr double kRightScale = 1.01;  // true right wheel travel / encoder-derived travel
  constexpr double kBias_rad_s = 0.005;
  constexpr double kGyroSigma = 0.005;
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  EkfConfig c;
  c.dtheta_var_per_m = 4e-3;
  c.dtheta_var_per_rad = 2e-3;
  c.gyro_bias_rw_rad2_s3 = (mode == 2) ? 0.0 : 1e-9;
  Ekf ekf(c);
  Ekf::Mat P0 = Ekf::Mat::Zero();
  P0.diagonal() << 1e-6, 1e-6, 1e-6, 1e-4, 1e-4, (mode == 2) ? 0.0 : 1e-4;
  ekf.reset(0.0, Ekf::Vec::Zero(), P0);
  double x = 0.0, y = 0.0, th = 0.0, t = 0.0, sq = 0.0;
  size_t n = 0;
  for (const Segment& seg : square_drive(4, 3.0, 10.0)) {
    const int steps = static_cast<int>(std::lround(seg.duration_s / kDt));
    for (int k = 0; k < steps; ++k) {
      // True wheel travel for the commanded motion, on the true track.
      const double dl_true = (seg.v_m_s - 0.5 * kTrackTrue_m * seg.omega_rad_s) * kDt;
      const double dr_true = (seg.v_m_s + 0.5 * kTrackTrue_m * seg.omega_rad_s) * kDt;
      const double ds = 0.5 * (dl_true + dr_true);
      const double dth = (dr_true - dl_true) / kTrackTrue_m;
      const double mid = th + 0.5 * dth;
      x += ds * std::cos(mid);
      y += ds * std::sin(mid);
      th += dth;
      // Encoders: right reads short by the scale error, both with 0.5 % slip noise.
      const double slip = 0.005;
      const double dl_meas = dl_true * (1.0 + slip * g(rng));
      const double dr_meas = dr_true / kRightScale * (1.0 + slip * g(rng));
      t += kDt;
      ekf.predict_wheels(t, dl_meas, dr_meas, kTrackModel_m);
      if (mode != 0)
        ekf.update_gyro(t, dth / kDt + kBias_rad_s + kGyroSigma * g(rng), kGyroSigma * kGyroSigma);
      const double e = wrap_angle_rad(ekf.theta_rad() - th);
      sq += e * e;
      ++n;
    }
  }
  HeadingErrors r;
  r.rms_rad = std::sqrt(sq / static_cast<double>(n));
  r.final_rad = wrap_angle_rad(ekf.theta_rad() - th);
  r.final_pos_m = std::hypot(ekf.x_m() - x, ekf.y_m() - y);
  return r;
}

TEST(EkfConsistency, GyroBiasStateBeatsPureOdometryOnSystematicWheelError) {
  const HeadingErrors odo = run_systematic(0, 5);
  const HeadingErrors fused = run_systematic(1, 5);
  const HeadingErrors no_bias = run_systematic(2, 5);
  constexpr double kDeg = 180.0 / kPi;
  std::printf("[ HEADING ] 4 squares of 3 m (48 m, %s): RMS / final heading error, end position\n",
              "right wheel +1 %, track +2 %, gyro bias 0.005 rad/s");
  std::printf("[ HEADING ] pure odometry         %7.2f deg / %7.2f deg, %.2f m\n",
              odo.rms_rad * kDeg, odo.final_rad * kDeg, odo.final_pos_m);
  std::printf("[ HEADING ] fused, bias state     %7.2f deg / %7.2f deg, %.2f m\n",
              fused.rms_rad * kDeg, fused.final_rad * kDeg, fused.final_pos_m);
  std::printf("[ HEADING ] fused, no bias state  %7.2f deg / %7.2f deg, %.2f m\n",
              no_bias.rms_rad * kDeg, no_bias.final_rad * kDeg, no_bias.final_pos_m);
  EXPECT_LT(fused.rms_rad, 0.2 * odo.rms_rad);
  EXPECT_LT(std::fabs(fused.final_rad), 0.2 * std::fabs(odo.final_rad));
  EXPECT_LT(fused.rms_rad, no_bias.rms_rad);
  EXPECT_LT(fused.final_pos_m, 0.5 * odo.final_pos_m);
}

}  // namespace
}  // namespace hm::fusion
