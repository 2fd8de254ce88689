// The EKF on the real robot_localization regression logs (shared/cases/external), compared with
// the upstream EKF's final position and tolerance (expected_final_positions.txt). Our filter is
// planar, so the comparison is on (x, y); z is not estimated. Skipped when the data is absent.
#include "hm/bridge/fusion/replay.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

namespace hm::fusion {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Bag {
  const char* name;
  const char* odom_csv;
  ImuMount mount;
  double expected_x_m, expected_y_m, tolerance_m;  // upstream EKF oracle
};

std::string dir() {
  return std::string(HM_SHARED_DIR) + "/cases/external/robot-localization-imu-odom-bags/";
}

ReplayOptions tuning() {
  ReplayOptions o;
  // Skid-steer wheel heading is poor: trust it little per metre and per radian.
  o.ekf.dtheta_var_per_m = 0.05;
  o.ekf.dtheta_var_per_rad = 0.1;
  o.ekf.ds_var_per_m = 1e-3;
  // Both logs' gyros are factory-calibrated: a small, slowly varying bias. A loose bias prior
  // lets the bias absorb wheel heading errors when no absolute heading is fused.
  o.bias_var_rad2_s2 = 1e-6;
  o.ekf.gyro_bias_rw_rad2_s3 = 1e-10;
  return o;
}

void run_bag(const Bag& bag) {
  const std::string base = dir() + bag.name + "/";
  if (!std::ifstream(base + bag.odom_csv)) GTEST_SKIP() << "no data at " << base;
  std::vector<OdomSample> odom;
  std::string error;
  ASSERT_EQ(load_odom_csv(base + bag.odom_csv, odom, error), Status::Ok) << error;

  auto replay = [&](const ReplayOptions& o, ReplayResult& r) {
    CsvImuReplay imu;
    ASSERT_EQ(imu.open(base + "imu__data.csv", bag.mount), Status::Ok) << imu.last_error();
    ASSERT_EQ(imu.format(), CsvImuReplay::Format::RobotLocalization);
    ASSERT_EQ(replay_odom_imu(odom, imu, o, r, error), Status::Ok) << error;
  };
  ReplayResult fused, gyro_only, wheels_only;
  replay(tuning(), fused);
  ReplayOptions o = tuning();
  o.fuse_imu_heading = false;
  replay(o, gyro_only);
  o.fuse_gyro = false;
  replay(o, wheels_only);

  auto err = [&](const ReplayResult& r) {
    return std::hypot(r.x_m - bag.expected_x_m, r.y_m - bag.expected_y_m);
  };
  const MeasCounters& h = fused.counters[static_cast<size_t>(Meas::Heading)];
  const MeasCounters& g = fused.counters[static_cast<size_t>(Meas::Gyro)];
  std::printf("[ %s ] %zu odom, %zu imu rows; upstream EKF (%.4f, %.4f), tolerance %.4f m\n",
              bag.name, fused.odom_samples, fused.imu_samples, bag.expected_x_m, bag.expected_y_m,
              bag.tolerance_m);
  std::printf("[ %s ] fused (gyro + IMU yaw)  end (%.3f, %.3f)  error %.3f m  bias %.5f rad/s\n",
              bag.name, fused.x_m, fused.y_m, err(fused), fused.gyro_bias_rad_s);
  std::printf("[ %s ]   heading applied %u gated %u stale %u; gyro applied %u gated %u\n", bag.name,
              h.applied, h.gated, h.stale, g.applied, g.gated);
  std::printf("[ %s ] gyro only (no IMU yaw)  end (%.3f, %.3f)  error %.3f m  bias %.5f rad/s\n",
              bag.name, gyro_only.x_m, gyro_only.y_m, err(gyro_only), gyro_only.gyro_bias_rad_s);
  std::printf("[ %s ] wheels only (our EKF)   end (%.3f, %.3f)  error %.3f m\n", bag.name,
              wheels_only.x_m, wheels_only.y_m, err(wheels_only));
  std::printf("[ %s ] wheel controller's own odometry end (%.3f, %.3f)\n", bag.name,
              fused.odom_end_x_m, fused.odom_end_y_m);
  EXPECT_LT(err(fused), bag.tolerance_m);
}

TEST(RobotLocalizationBags, Test1HuskyEndPositionWithinUpstreamTolerance) {
  run_bag({"test1_husky", "husky_velocity_controller__odom.csv",
           ImuMount::from_ypr(-kPi / 2.0, 0.0, kPi / 2.0), -40.0454, -76.9988, 1.0452});
}

TEST(RobotLocalizationBags, Test2JackalEndPositionWithinUpstreamTolerance) {
  run_bag(
      {"test2_jackal", "jackal_velocity_controller__odom.csv", ImuMount(), 1.0206, 3.4292, 0.1383});
}

}  // namespace
}  // namespace hm::fusion
