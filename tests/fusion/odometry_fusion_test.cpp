// OdometryFusion driven by timestamped setters, without bytes: which gyro samples an odometry
// interval takes, the clock mapping, the gyro carrying the heading, and a firmware pose shift that
// must not look like motion. Expected values are computed by hand from the setters' contracts.
#include <gtest/gtest.h>

#include <cmath>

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
