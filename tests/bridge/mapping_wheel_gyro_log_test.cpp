// Range logs with a gyro column (docs/log-format.md): the columns are read, and the replay's
// fusion (fusion::fuse_wheel_gyro, the live run's OdometryFusion) takes the heading from the gyro
// and the distance from the wheels.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "hm/bridge/fusion/wheel_gyro_log.hpp"
#include "hm/bridge/mapping/range_log.hpp"

namespace hm {
namespace {

std::string write_log(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

constexpr const char* kGyroHeader =
    "# handymap-log 1\n"
    "# sonar 0 0 0 20\n"
    "t_s,x_m,y_m,theta_rad,r0_m,gyro_z_rad_s,enc_l,enc_r\n";

TEST(WheelGyroLog, TheGyroAndCountColumnsAreRead) {
  const std::string path = write_log(
      "gyro.csv", std::string(kGyroHeader) + "0.0,0,0,0,1.0,0.0,0,0\n0.1,0.01,0,0,,0.25,12,14\n");
  mapping::RangeLog log;
  std::string error;
  ASSERT_TRUE(mapping::read_range_log(path, log, error)) << error;
  EXPECT_TRUE(log.has_gyro);
  EXPECT_TRUE(log.has_counts);
  ASSERT_EQ(log.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(log.rows[1].gyro_z_rad_s, 0.25);
  EXPECT_EQ(log.rows[1].enc_left_counts, 12);
  EXPECT_EQ(log.rows[1].enc_right_counts, 14);
  // Without the counts, and refused when a count is no whole number.
  const std::string no_counts =
      write_log("gyro2.csv",
                "# handymap-log 1\n# sonar 0 0 0 20\nt_s,x_m,y_m,theta_rad,r0_m,gyro_z_rad_s\n"
                "0.0,0,0,0,1.0,0.1\n");
  ASSERT_TRUE(mapping::read_range_log(no_counts, log, error)) << error;
  EXPECT_TRUE(log.has_gyro);
  EXPECT_FALSE(log.has_counts);
  const std::string bad =
      write_log("gyro3.csv", std::string(kGyroHeader) + "0.0,0,0,0,1.0,0.0,1.5,0\n");
  EXPECT_FALSE(mapping::read_range_log(bad, log, error));
  EXPECT_NE(error.find("gyro3.csv:4: enc_l ('1.5') is not a whole number"), std::string::npos)
      << error;
}

// A robot drives a circle of radius 1 m at 0.2 m/s. Its wheels' dead reckoning has the base 10 %
// too wide (the heading turns 10 % too slowly); the gyro is exact. Fused, the heading is the
// gyro's and the path closes; the wheels alone do not.
TEST(WheelGyroLog, TheHeadingComesFromTheGyroAndTheDistanceFromTheWheels) {
  const double v = 0.2, omega = 0.2, dt = 0.1;
  std::vector<fusion::WheelGyroRow> rows;
  geo::Pose2 odo;
  const int steps = static_cast<int>(std::lround(2.0 * geo::kPi / omega / dt));
  for (int k = 0; k <= steps; ++k) {
    fusion::WheelGyroRow r;
    r.t_s = k * dt;
    if (k > 0) {
      const double dth = omega * dt / 1.1;  // the wheels' (wrong) heading change
      odo.x_m += v * dt * std::cos(odo.theta_rad + 0.5 * dth);
      odo.y_m += v * dt * std::sin(odo.theta_rad + 0.5 * dth);
      odo.theta_rad = geo::wrap_rad(odo.theta_rad + dth);
      r.gyro_z_rad_s = omega;
    }
    r.odometry = odo;
    rows.push_back(r);
  }
  const fusion::WheelGyroFusion f = fusion::fuse_wheel_gyro(rows);
  ASSERT_EQ(f.poses.size(), rows.size());
  EXPECT_EQ(f.gyro_samples, static_cast<uint64_t>(steps));
  const geo::Pose2& end = f.poses.back();
  EXPECT_LT(std::hypot(end.x_m, end.y_m), 0.05) << end.x_m << ", " << end.y_m;
  EXPECT_LT(std::fabs(geo::wrap_rad(end.theta_rad)), 0.02);
  // Half way round the fused robot faces backwards, 2 m up (the wheels are 18 deg short of it).
  const geo::Pose2& half = f.poses[rows.size() / 2];
  EXPECT_NEAR(std::fabs(geo::wrap_rad(half.theta_rad)), geo::kPi, 0.03);
  EXPECT_NEAR(half.y_m, 2.0, 0.05);
  EXPECT_GT(std::hypot(odo.x_m, odo.y_m), 0.15);  // the wheels alone miss the start
}

// Standing still with unchanged counts lets the filter learn a gyro bias (the standing rows are
// gathered three to an interval, as its rest test needs); the heading then stays put.
TEST(WheelGyroLog, StandingStillTheBiasIsLearnt) {
  std::vector<fusion::WheelGyroRow> rows;
  for (int k = 0; k < 400; ++k) {
    fusion::WheelGyroRow r;
    r.t_s = k * 0.02;
    r.gyro_z_rad_s = k > 0 ? 0.01 : 0.0;  // a 0.01 rad/s bias, the robot at rest
    r.has_counts = true;
    rows.push_back(r);
  }
  const fusion::WheelGyroFusion f = fusion::fuse_wheel_gyro(rows);
  EXPECT_GT(f.rest_intervals, 50u);
  EXPECT_NEAR(f.gyro_bias_rad_s, 0.01, 0.002);
  // Unchecked, 8 s x 0.01 rad/s would turn the heading by 0.08 rad.
  EXPECT_LT(std::fabs(f.poses.back().theta_rad), 0.02);
}

}  // namespace
}  // namespace hm
