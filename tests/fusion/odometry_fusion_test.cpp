// OdometryFusion driven by timestamped setters, without bytes: which gyro samples an odometry
// interval takes, the clock mapping, the gyro carrying the heading, and a firmware pose shift that
// must not look like motion. Expected values are computed by hand from the setters' contracts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "hm/bridge/fusion/odometry_fusion.hpp"

namespace hm::fusion {
namespace {

ImuSample gyro(double t_s, double rate_rad_s, double var = 0.0) {
  ImuSample s;
  s.time_s = t_s;
  s.gyro_z_rad_s = rate_rad_s;
  s.gyro_var_rad2_s2 = var;
  return s;
}

TEST(OdometryFusion, EachOdometryTakesTheGyroSamplesUpToItsTime) {
  // 100 Hz gyro, 10 Hz odometry of a robot at rest (no count, motors off): the odometry at
  // t = 1.0 s has taken the samples 0.005 .. 0.995 (100) and left the rest queued. An interval is
  // at rest only after two quiet ones: one bias update each from t = 0.2 s on (9).
  OdometryFusion f;
  for (int k = 0; k <= 200; ++k) f.push_imu(gyro(0.005 + 0.01 * k, 0.0));
  for (int i = 0; i <= 10; ++i) {
    const double t_s = f.sync_clock(100u * static_cast<uint32_t>(i), 0.1 * i);
    f.on_odometry(t_s, geo::Pose2{}, WheelReport{0, 0, true});
  }
  EXPECT_EQ(f.imu_samples(), 100u);
  EXPECT_EQ(f.imu_pending(), 101u);
  EXPECT_EQ(f.rest_intervals(), 9u);
  EXPECT_EQ(f.ekf().counters(Meas::Gyro).applied, 9u);
}

TEST(OdometryFusion, AMovingRobotLearnsNoBias) {
  // Motors on but no count yet (the robot creeps): not at rest, so the gyro's small rate is taken
  // for motion, not for bias.
  OdometryFusion f;
  for (int k = 0; k <= 200; ++k) f.push_imu(gyro(0.005 + 0.01 * k, 0.01));
  for (int i = 0; i <= 10; ++i) {
    const double t_s = f.sync_clock(100u * static_cast<uint32_t>(i), 0.1 * i);
    f.on_odometry(t_s, geo::Pose2{}, WheelReport{0, 0, false});
  }
  EXPECT_EQ(f.rest_intervals(), 0u);
  EXPECT_DOUBLE_EQ(f.ekf().gyro_bias_rad_s(), 0.0);
  EXPECT_NEAR(f.pose().theta_rad, 0.01 * (1.0 - 0.005), 2e-4);  // the gyro turned it
}

// A robot at rest at start-up (noise-free gyro), driven for 3 s, then stopped: the chassis rocks
// and coasts below a count, the gyro shows a damped wobble. Its samples scatter, and so does the
// interval mean, by about the same: a rest test against the scatter accepts such intervals and
// takes the wobble for bias (whose error the filter then integrates back over the time since the
// last rest). Against the gyro's noise learnt at start-up it waits for the wobble to die out.
TEST(OdometryFusion, ARockingStopIsNotTakenForBias) {
  OdometryFusion f;
  const auto rate = [](double t) {
    if (t < 2.0) return 0.0;
    if (t < 5.0) return 0.3;  // turning
    const double u = t - 5.0;
    return 0.05 * std::exp(-u / 0.3) * std::cos(2.0 * 3.14159265358979 * 12.0 * u);
  };
  for (int k = 1; k <= 1600; ++k) {
    const double t = 0.005 * k;
    f.push_imu(gyro(t, rate(t - 0.0025)));  // each sample: the mean over its period, to O(dt^2)
  }
  // True heading at t: the integral of the rate (midpoint rule on the samples' periods).
  const auto heading_at = [&](double t) {
    double h = 0.0;
    for (int k = 1; 0.005 * k <= t + 1e-9; ++k) h += rate(0.005 * k - 0.0025) * 0.005;
    return h;
  };
  int32_t counts = 0;
  double worst_heading_rad = 0.0;
  double worst_bias_rad_s = 0.0;
  for (int i = 0; i <= 79; ++i) {
    const double t_s = f.sync_clock(100u * static_cast<uint32_t>(i), 0.1 * i);
    const bool moving = t_s > 2.0 && t_s <= 5.05;
    if (moving) counts += 5;
    const double fw_theta = 0.3 * std::clamp(t_s - 2.0, 0.0, 3.0);
    f.on_odometry(t_s, geo::Pose2{0.0, 0.0, fw_theta}, WheelReport{counts, -counts, !moving});
    worst_heading_rad =
        std::max(worst_heading_rad, std::fabs(geo::wrap_rad(f.pose().theta_rad - heading_at(t_s))));
    worst_bias_rad_s = std::max(worst_bias_rad_s, std::fabs(f.ekf().gyro_bias_rad_s()));
  }
  EXPECT_GT(f.rest_intervals(), 20u);  // the start-up rest and the stop once it is still
  // The wobble (up to 0.05 rad/s) never became bias. Measured: 4e-6 rad/s and 1e-5 rad; the
  // scatter-based test accepts 16 rocking intervals and reaches 5e-5 rad/s and 4e-4 rad.
  EXPECT_LT(worst_bias_rad_s, 2e-5);
  EXPECT_LT(worst_heading_rad, 1e-4);
}

// The heading error the bias's uncertainty builds up since the last rest: small after the
// start-up rest, growing while the robot moves, cut back by the next rest.
TEST(OdometryFusion, HeadingDriftSinceRestGrowsAndARestCutsIt) {
  OdometryFusion f;
  for (int k = 1; k <= 12000; ++k) f.push_imu(gyro(0.005 * k, 0.0, 1e-6));
  int32_t counts = 0;
  double at_start = 0.0, moved = 0.0;
  for (int i = 0; i <= 599; ++i) {
    const double t_s = f.sync_clock(100u * static_cast<uint32_t>(i), 0.1 * i);
    const bool moving = t_s > 2.0 && t_s <= 52.0;
    if (moving) counts += 5;
    f.on_odometry(t_s, geo::Pose2{0.001 * counts, 0.0, 0.0}, WheelReport{counts, counts, !moving});
    if (i == 20) at_start = f.heading_drift_since_rest_rad(t_s);
    if (i == 520) moved = f.heading_drift_since_rest_rad(t_s);
  }
  EXPECT_GT(moved, 20.0 * at_start);
  EXPECT_LT(f.heading_drift_since_rest_rad(f.time_s()), 0.1 * moved);
  // 50 s at the bias's standard deviation of a few 1e-4 rad/s: of the order of 0.01 rad.
  EXPECT_GT(moved, 1e-3);
  EXPECT_LT(moved, 0.1);
}

// A gyro whose zero-rate offset lies far outside the filter's prior (0.5 rad/s: ten sigma): every
// rest update is gated, so the bias would never be learnt. After a second of gated rests the bias
// starts over from their mean, and the rests after that are fused.
TEST(OdometryFusion, ABiasOutsideThePriorIsStartedOver) {
  OdometryFusion f;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.002);
  for (int k = 1; k <= 600; ++k) f.push_imu(gyro(0.005 * k, 0.5 + noise(rng)));
  for (int i = 0; i <= 29; ++i) {
    const double t_s = f.sync_clock(100u * static_cast<uint32_t>(i), 0.1 * i);
    f.on_odometry(t_s, geo::Pose2{}, WheelReport{0, 0, true});
  }
  EXPECT_EQ(f.bias_resets(), 1u);
  EXPECT_GE(f.gyro_gated_intervals(), 10u);
  EXPECT_GT(f.rest_intervals(), 10u);  // fused once the bias is near
  EXPECT_NEAR(f.ekf().gyro_bias_rad_s(), 0.5, 1e-3);
  EXPECT_LT(f.heading_drift_since_rest_rad(f.time_s()), 1e-3);
}

TEST(OdometryFusion, PongClockReplacesTheLatencyBound) {
  // Telemetry always arrives 11 ms after its stamp (sensing to the end of the frame on the wire):
  // the latency bound is 11 ms off. A Ping/Pong with a 4 ms round trip pins the offset to within
  // 2 ms of the truth (offset 100 s here).
  OdometryFusion f;
  EXPECT_NEAR(f.sync_clock(1000, 101.011), 101.011, 1e-12);
  f.on_pong(1500, 101.498, 101.502);
  EXPECT_NEAR(f.sync_clock(2000, 102.011), 102.000, 0.002);
}

TEST(OdometryFusion, ClockOffsetIsTheSmallestLatency) {
  OdometryFusion f;
  EXPECT_DOUBLE_EQ(f.sync_clock(1000, 5.030), 5.030);  // first: offset 4.030 s
  EXPECT_DOUBLE_EQ(f.sync_clock(1100, 5.110), 5.110);  // latency 10 ms: the new smallest
  EXPECT_DOUBLE_EQ(f.sync_clock(1200, 5.300), 5.210);  // a late frame does not move the offset
  EXPECT_FALSE(f.clock_restarted(1300));
  EXPECT_TRUE(f.clock_restarted(50));
  f.on_board_reset();
  EXPECT_FALSE(f.clock_restarted(50));
  EXPECT_DOUBLE_EQ(f.sync_clock(50, 9.0), 9.0);  // a new boot: a new offset
}

TEST(OdometryFusion, GyroCarriesTheHeadingOverScaledWheelOdometry) {
  // The robot turns at 0.5 rad/s for 2 s. Its wheels over-read the turn by 5 % (a base-width
  // error), the gyro (200 Hz, bias 0) is right: the fused heading follows the gyro.
  OdometryFusion f;
  for (int k = 1; k <= 400; ++k) f.push_imu(gyro(0.005 * k, 0.5, 4e-6));
  for (int i = 0; i <= 20; ++i) {
    const double t_s = f.sync_clock(100u * static_cast<uint32_t>(i), 0.1 * i);
    f.on_odometry(t_s, geo::Pose2{0.0, 0.0, geo::wrap_rad(1.05 * 0.5 * 0.1 * i)},
                  WheelReport{i, -i, false});
  }
  EXPECT_EQ(f.ekf().counters(Meas::Gyro).gated, 0u);
  EXPECT_NEAR(f.pose().theta_rad, 1.0, 0.01);  // the wheels say 1.05
}

TEST(OdometryFusion, AFirmwarePoseShiftIsNotMotion) {
  // The robot stands still at (1, 0); the firmware then applies a correction of +0.5 m in x and
  // reports (1.5, 0). Told of the shift, the filter sees no motion.
  OdometryFusion f;
  f.on_odometry(f.sync_clock(0, 0.0), geo::Pose2{1.0, 0.0, 0.0}, WheelReport{});
  f.on_odometry(f.sync_clock(100, 0.1), geo::Pose2{1.0, 0.0, 0.0}, WheelReport{});
  f.on_firmware_pose_shifted(0.5, 0.0, 0.0);
  f.on_odometry(f.sync_clock(200, 0.2), geo::Pose2{1.5, 0.0, 0.0}, WheelReport{});
  EXPECT_NEAR(f.pose().x_m, 1.0, 1e-9);
  // Without being told, the same report is 0.5 m of motion.
  OdometryFusion g;
  g.on_odometry(g.sync_clock(0, 0.0), geo::Pose2{1.0, 0.0, 0.0}, WheelReport{});
  g.on_odometry(g.sync_clock(100, 0.1), geo::Pose2{1.0, 0.0, 0.0}, WheelReport{});
  g.on_odometry(g.sync_clock(200, 0.2), geo::Pose2{1.5, 0.0, 0.0}, WheelReport{});
  EXPECT_NEAR(g.pose().x_m, 1.5, 1e-6);
}

TEST(OdometryFusion, NotStartedBeforeTheFirstOdometry) {
  OdometryFusion f;
  EXPECT_FALSE(f.started());
  EXPECT_DOUBLE_EQ(f.pose().x_m, 0.0);
  f.on_odometry(f.sync_clock(0, 0.0), geo::Pose2{0.2, -0.1, 0.3}, WheelReport{});
  EXPECT_TRUE(f.started());
  EXPECT_DOUBLE_EQ(f.pose().x_m, 0.2);
  EXPECT_DOUBLE_EQ(f.pose().y_m, -0.1);
  EXPECT_DOUBLE_EQ(f.pose().theta_rad, 0.3);
}

}  // namespace
}  // namespace hm::fusion
