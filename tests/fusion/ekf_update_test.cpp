// EKF updates: magnetometer gating and default-off, landmarks, absolute pose, counters, invalid
// input, Joseph-form covariance against the textbook scalar Kalman formulas.
#include "hm/bridge/fusion/ekf.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hm::fusion {
namespace {

constexpr double kPi = 3.14159265358979323846;

Ekf settled_filter(const EkfConfig& c, double theta_rad, double theta_var) {
  Ekf ekf(c);
  Ekf::Vec s = Ekf::Vec::Zero();
  s(kTheta) = theta_rad;
  Ekf::Mat P = Ekf::Mat::Zero();
  P.diagonal() << 0.01, 0.01, theta_var, 0.01, 0.01, 1e-4;
  ekf.reset(10.0, s, P);
  return ekf;
}

TEST(EkfUpdate, MagnetometerIsOffByDefault) {
  Ekf ekf = settled_filter(EkfConfig(), 0.0, 0.01);
  const Ekf::Vec before = ekf.state();
  EXPECT_EQ(ekf.update_mag_heading(10.0, 0.05, 0.01), Outcome::Disabled);
  EXPECT_EQ(ekf.state(), before);
  EXPECT_EQ(ekf.counters(Meas::Mag).disabled, 1u);
}

TEST(EkfUpdate, GatingRejectsAnOutlierMagnetometerReading) {
  EkfConfig c;
  c.mag_enabled = true;
  Ekf ekf = settled_filter(c, 0.2, 0.01);  // sigma 0.1 rad
  const Ekf::Vec before = ekf.state();
  const Ekf::Mat P_before = ekf.covariance();
  // 90 degrees off (a steel cabinet): NIS = (pi/2)^2 / (0.01 + 0.0025) ~ 197 > 9.
  EXPECT_EQ(ekf.update_mag_heading(10.0, 0.2 + kPi / 2.0, 0.0025), Outcome::Gated);
  EXPECT_EQ(ekf.state(), before);
  EXPECT_EQ(ekf.covariance(), P_before);
  EXPECT_EQ(ekf.counters(Meas::Mag).gated, 1u);
  EXPECT_NEAR(ekf.last_nis(), (kPi / 2.0) * (kPi / 2.0) / 0.0125, 1e-9);
  // A plausible reading 0.1 rad off passes and moves theta by the scalar Kalman gain.
  EXPECT_EQ(ekf.update_mag_heading(10.0, 0.3, 0.0025), Outcome::Applied);
  EXPECT_NEAR(ekf.theta_rad(), 0.2 + 0.1 * 0.01 / 0.0125, 1e-12);
  EXPECT_NEAR(ekf.covariance()(kTheta, kTheta), 0.01 * 0.0025 / 0.0125, 1e-12);
  EXPECT_EQ(ekf.counters(Meas::Mag).applied, 1u);
}

TEST(EkfUpdate, HeadingInnovationIsWrapped) {
  Ekf ekf = settled_filter(EkfConfig(), kPi - 0.05, 0.01);
  // Measured -pi + 0.05 is only 0.1 rad away across the +-pi seam.
  EXPECT_EQ(ekf.update_heading(10.0, -kPi + 0.05, 0.01), Outcome::Applied);
  EXPECT_NEAR(std::fabs(ekf.theta_rad()), kPi, 1e-9);  // halfway: exactly on the seam
  EXPECT_GE(ekf.theta_rad(), -kPi);
  EXPECT_LT(ekf.theta_rad(), kPi);
}

TEST(EkfUpdate, LandmarkCorrectsOneCoordinateAndGatesAConfusedLine) {
  Ekf ekf = settled_filter(EkfConfig(), 0.0, 1e-6);
  // Sensor 0.1 m ahead sees the line x = 0.15: the robot is at 0.05, the filter says 0.
  EXPECT_EQ(ekf.update_landmark(10.0, Axis::X, 0.15, 0.1, 0.0, 0.0001), Outcome::Applied);
  EXPECT_NEAR(ekf.x_m(), 0.05 * 0.01 / 0.0101, 1e-6);
  EXPECT_NEAR(ekf.y_m(), 0.0, 1e-9);
  // The next line 1 m further is not this one: gated.
  EXPECT_EQ(ekf.update_landmark(10.0, Axis::X, 1.15, 0.1, 0.0, 0.0001), Outcome::Gated);
  EXPECT_EQ(ekf.counters(Meas::Landmark).gated, 1u);
}

TEST(EkfUpdate, PoseUpdateAndStaleAndInvalid) {
  Ekf ekf = settled_filter(EkfConfig(), 0.0, 0.01);
  EXPECT_EQ(ekf.update_pose(10.0, 0.1, -0.1, 0.05, 0.01, 0.01, 0.01), Outcome::Applied);
  EXPECT_NEAR(ekf.x_m(), 0.05, 1e-9);
  EXPECT_NEAR(ekf.y_m(), -0.05, 1e-9);
  EXPECT_NEAR(ekf.theta_rad(), 0.025, 1e-9);
  EXPECT_EQ(ekf.update_pose(5.0, 0.0, 0.0, 0.0, 0.01, 0.01, 0.01), Outcome::Stale);
  EXPECT_EQ(ekf.update_gyro(10.0, NAN, 1e-4), Outcome::Invalid);
  EXPECT_EQ(ekf.update_gyro(10.0, 0.0, 0.0), Outcome::Invalid);
  EXPECT_EQ(ekf.predict(10.0, 0.1, 0.0), Outcome::Invalid);  // time does not advance
  EXPECT_EQ(ekf.counters(Meas::Pose).stale, 1u);
  EXPECT_EQ(ekf.counters(Meas::Gyro).invalid, 2u);
}

TEST(EkfUpdate, GyroAtRestEstimatesBiasAndPredictGrowsCovarianceWithDistance) {
  EkfConfig c;
  Ekf ekf(c);
  Ekf::Mat P0 = Ekf::Mat::Zero();
  P0.diagonal() << 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-4;
  ekf.reset(0.0, Ekf::Vec::Zero(), P0);
  double t = 0.0;
  for (int k = 0; k < 500; ++k) {
    t += 0.02;
    ekf.predict(t, 0.0, 0.0);
    ekf.update_gyro(t, 0.01, 1e-4);
  }
  EXPECT_NEAR(ekf.gyro_bias_rad_s(), 0.01, 1e-3);
  const double var_before = ekf.covariance()(kTheta, kTheta);
  ekf.predict(t + 0.02, 1.0, 0.0);  // 1 m straight in one step
  EXPECT_NEAR(ekf.covariance()(kTheta, kTheta) - var_before,
              c.dtheta_var_per_m * 1.0 + c.dtheta_var_floor_rad2, 1e-9);
}

TEST(EkfPredict, RelativeMovesThePoseByTheOdometrysRelativePose) {
  // The odometry frame moved 0.1 m forward and 0.02 m left and turned 0.3 rad; the filter,
  // facing 1 rad, moves by that vector turned by 1 rad (not along its mid-interval heading).
  Ekf ekf = settled_filter(EkfConfig(), 1.0, 1e-4);
  ASSERT_EQ(ekf.predict_relative(10.1, 0.1, 0.02, 0.3), Outcome::Applied);
  EXPECT_NEAR(ekf.x_m(), 0.1 * std::cos(1.0) - 0.02 * std::sin(1.0), 1e-12);
  EXPECT_NEAR(ekf.y_m(), 0.1 * std::sin(1.0) + 0.02 * std::cos(1.0), 1e-12);
  EXPECT_NEAR(ekf.theta_rad(), 1.3, 1e-12);
  EXPECT_EQ(ekf.predict_relative(10.1, 0.1, 0.0, 0.0), Outcome::Invalid);  // time must advance
}

TEST(EkfPredict, GyroTurnsByTheRateLessBiasAndPlacesTheWheelsDisplacement) {
  Ekf ekf = settled_filter(EkfConfig(), 0.5, 1e-4);
  Ekf::Vec s = ekf.state();
  s(kBias) = 0.01;
  ekf.reset(10.0, s, ekf.covariance());
  // Wheels: an arc of 0.1 m chord turning 0.08 rad (chord at 0.04 rad in their start frame).
  // Gyro: 0.51 rad/s for 0.1 s less the bias 0.01 = 0.05 rad of turn.
  const double chord = 0.1;
  ASSERT_EQ(
      ekf.predict_gyro(10.1, chord * std::cos(0.04), chord * std::sin(0.04), 0.08, 0.51, 1e-6),
      Outcome::Applied);
  EXPECT_NEAR(ekf.theta_rad(), 0.55, 1e-12);
  EXPECT_NEAR(ekf.omega_rad_s(), 0.5, 1e-12);
  // The chord lies at half the gyro's turn from the start heading: 0.5 + 0.025.
  EXPECT_NEAR(ekf.x_m(), chord * std::cos(0.525), 1e-12);
  EXPECT_NEAR(ekf.y_m(), chord * std::sin(0.525), 1e-12);
  EXPECT_NEAR(ekf.v_m_s(), chord / 0.1, 1e-12);
  EXPECT_NEAR(ekf.gyro_bias_rad_s(), 0.01, 1e-15);  // the wheels' 0.08 rad says nothing of it
  EXPECT_EQ(ekf.predict_gyro(10.2, 0.0, 0.0, 0.0, 0.0, 0.0), Outcome::Invalid);  // variance 0
}

TEST(EkfPredict, GyroCovarianceFollowsTheChainRuleThroughTheBias) {
  // P' = F P F^T + G U G^T + Q with F the finite-difference Jacobian of the whole step, the bias
  // entering through dtheta = (gyro - b) dt, and U = diag(var ds, gyro var dt^2).
  EkfConfig c;
  Ekf ekf(c);
  Ekf::Vec s;
  s << 1.0, -2.0, 0.7, 0.3, 0.2, 0.02;
  Ekf::Mat P0 = Ekf::Mat::Identity() * 1e-3;
  P0(kTheta, kBias) = P0(kBias, kTheta) = -2e-4;
  ekf.reset(5.0, s, P0);
  const double dt = 0.1, dx = 0.08, dy = 0.01, dthw = 0.1, g = 0.9, gvar = 2e-5;
  ASSERT_EQ(ekf.predict_gyro(5.0 + dt, dx, dy, dthw, g, gvar), Outcome::Applied);
  auto step = [&](const Ekf::Vec& x, double gyro) {
    OdomIncrement u = relative_increment(dx, dy, dthw, dt);
    u.dtheta_rad = (gyro - x(kBias)) * dt;
    return motion_model<6>(x, u);
  };
  Ekf::Mat F;
  for (int i = 0; i < 6; ++i) {
    Ekf::Vec sp = s, sm = s;
    sp(i) += 1e-6;
    sm(i) -= 1e-6;
    Ekf::Vec d = step(sp, g) - step(sm, g);
    d(kTheta) = wrap_angle_rad(d(kTheta));
    F.col(i) = d / 2e-6;
  }
  Eigen::Matrix<double, 6, 1> Gg = (step(s, g + 1e-6) - step(s, g - 1e-6)) / 2e-6;
  const OdomIncrement u0 = relative_increment(dx, dy, dthw, dt);
  Ekf::Vec Gs = Ekf::Vec::Zero();  // d/d(ds): along the mid-interval heading, and v
  const double mid = s(kTheta) + 0.5 * (g - s(kBias)) * dt;
  Gs << std::cos(mid), std::sin(mid), 0.0, 1.0 / dt, 0.0, 0.0;
  const double ds_var =
      c.ds_var_floor_m2 + c.ds_var_per_m * std::fabs(u0.ds_m) + c.ds_scale_var * u0.ds_m * u0.ds_m;
  Ekf::Mat expected =
      F * P0 * F.transpose() + Gs * Gs.transpose() * ds_var + Gg * Gg.transpose() * gvar;
  expected(kBias, kBias) += c.gyro_bias_rw_rad2_s3 * dt;
  EXPECT_LT((ekf.covariance() - expected).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(F(kTheta, kBias), -dt, 1e-6);
  EXPECT_NEAR(F(kOmega, kBias), -1.0, 1e-6);
}

TEST(EkfPredict, RestAfterAGyroDriveCorrectsTheHeadingForTheBias) {
  // 60 s of driving with the gyro as heading input while its true bias is 0.004 rad/s and the
  // filter believes 0 +- 0.01: the heading drifts by +0.24 rad. At rest the gyro shows its bias;
  // the update learns it and, through cov(theta, b) = -t var(b), takes the drift back out.
  EkfConfig c;
  c.gyro_bias_rw_rad2_s3 = 0.0;
  Ekf ekf(c);
  Ekf::Mat P0 = Ekf::Mat::Zero();
  P0.diagonal() << 1e-6, 1e-6, 1e-6, 1.0, 1.0, 1e-4;
  ekf.reset(0.0, Ekf::Vec::Zero(), P0);
  const double bias = 0.004;
  double t = 0.0;
  for (int k = 0; k < 600; ++k) {  // true heading stays 0
    t += 0.1;
    ekf.predict_gyro(t, 0.02, 0.0, 0.0, bias, 1e-8);
  }
  EXPECT_NEAR(ekf.theta_rad(), 0.24, 1e-9);
  for (int k = 0; k < 20; ++k) {
    t += 0.1;
    ekf.predict_relative(t, 0.0, 0.0, 0.0);
    EXPECT_EQ(ekf.update_gyro(t, bias, 1e-8), Outcome::Applied);
  }
  EXPECT_NEAR(ekf.gyro_bias_rad_s(), bias, 1e-5);
  EXPECT_NEAR(ekf.theta_rad(), 0.0, 2e-3);
}

TEST(EkfUpdate, ResetBiasForgetsItsCorrelations) {
  Ekf ekf;
  for (int k = 1; k <= 50; ++k) ekf.predict_gyro(0.02 * k, 0.01, 0.0, 0.0, 0.1, 1e-4);
  ASSERT_NE(ekf.covariance()(kTheta, kBias), 0.0);  // the gyro as heading input correlates them
  const Ekf::Vec before = ekf.state();
  EXPECT_EQ(ekf.reset_bias(0.25, 1e-6), Outcome::Applied);
  EXPECT_DOUBLE_EQ(ekf.gyro_bias_rad_s(), 0.25);
  EXPECT_DOUBLE_EQ(ekf.covariance()(kBias, kBias), 1e-6);
  for (int i = 0; i < kBias; ++i) {
    EXPECT_EQ(ekf.covariance()(i, kBias), 0.0);
    EXPECT_EQ(ekf.covariance()(kBias, i), 0.0);
    EXPECT_EQ(ekf.state()(i), before(i));
  }
  EXPECT_EQ(ekf.reset_bias(std::nan(""), 1e-6), Outcome::Invalid);
  EXPECT_EQ(ekf.reset_bias(0.1, 0.0), Outcome::Invalid);
  EXPECT_DOUBLE_EQ(ekf.gyro_bias_rad_s(), 0.25);
}

TEST(EkfUpdate, MagHeadingFromFieldComponents) {
  // North along map +y (pi/2). Robot facing north sees the field straight ahead.
  EXPECT_NEAR(mag_heading_rad(20.0, 0.0, kPi / 2.0), kPi / 2.0, 1e-12);
  // Robot facing map +x (east): north is to its left (+y body).
  EXPECT_NEAR(mag_heading_rad(0.0, 20.0, kPi / 2.0), 0.0, 1e-12);
  EXPECT_TRUE(std::isnan(mag_heading_rad(0.0, 0.0, 0.0)));
}

// The structured production filter and both dense references (the benchmark baselines) must
// agree step for step on every predict and update kind, to floating-point reordering.
template <typename A, typename B>
void expect_same_filter_run() {
  A a;
  B b;
  const Ekf::Mat P0 = Ekf::Mat::Identity() * 0.01;
  a.reset(0.0, typename A::Vec(Ekf::Vec::Zero()), typename A::Mat(P0));
  b.reset(0.0, typename B::Vec(Ekf::Vec::Zero()), typename B::Mat(P0));
  double t = 0.0;
  for (int k = 0; k < 400; ++k) {
    t += 0.02;
    const double dth = 0.004 * std::sin(0.05 * k);
    if (k % 3 == 2) {  // the gyro as heading input (F has a bias column)
      EXPECT_EQ(a.predict_gyro(t, 0.01, 0.001, dth, dth / 0.02 + 0.002, 1e-4),
                b.predict_gyro(t, 0.01, 0.001, dth, dth / 0.02 + 0.002, 1e-4));
    } else if (k % 3 == 1) {
      EXPECT_EQ(a.predict_relative(t, 0.01, -0.0005, dth),
                b.predict_relative(t, 0.01, -0.0005, dth));
    } else {
      EXPECT_EQ(a.predict(t, 0.01, dth), b.predict(t, 0.01, dth));
    }
    EXPECT_EQ(a.update_gyro(t, dth / 0.02 + 0.003, 1e-4),
              b.update_gyro(t, dth / 0.02 + 0.003, 1e-4));
    if (k % 7 == 0) {
      EXPECT_EQ(a.update_heading(t - 0.01, 0.02 * std::cos(0.01 * k), 1e-3),
                b.update_heading(t - 0.01, 0.02 * std::cos(0.01 * k), 1e-3));
    }
    if (k % 20 == 0) {
      EXPECT_EQ(a.update_landmark(t, Axis::Y, 0.0, 0.1, 0.0, 1e-4),
                b.update_landmark(t, Axis::Y, 0.0, 0.1, 0.0, 1e-4));
      EXPECT_EQ(a.update_pose(t, 0.01 * k, 0.0, 0.0, 0.01, 0.01, 0.1),
                b.update_pose(t, 0.01 * k, 0.0, 0.0, 0.01, 0.01, 0.1));
    }
  }
  EXPECT_EQ(a.counters(Meas::Gyro).applied, b.counters(Meas::Gyro).applied);
  EXPECT_GT(a.counters(Meas::Gyro).applied, 300U);
  EXPECT_LT((a.state() - b.state()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((a.covariance() - b.covariance()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((a.covariance() - a.covariance().transpose()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(EkfUpdate, StructuredFilterRunsTheDenseMath) {
  expect_same_filter_run<Ekf, BasicEkf<kStateSize, true>>();
}

TEST(EkfUpdate, DynamicBaselineRunsTheSameMath) {
  expect_same_filter_run<Ekf, BasicEkf<Eigen::Dynamic>>();
}

}  // namespace
}  // namespace hm::fusion
