// IMU sources: simulated FIFO, CSV replay in both formats (hand-made files), MPU-9250 decode
// against hand-computed values and the I2C error path. The I2C success path needs a real chip
// on /dev/i2c-N and cannot run here.
#include "hm/bridge/fusion/imu.hpp"
#include "hm/bridge/fusion/replay.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

namespace hm::fusion {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string write_temp(const char* name, const std::string& text) {
  const std::string path = std::string(HM_BIN_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(SimulatedImu, DeliversPushedSamplesInOrderThenEmpty) {
  SimulatedImu imu;
  ImuSample a, b, out;
  a.time_s = 1.0;
  a.gyro_z_rad_s = 0.1;
  b.time_s = 2.0;
  imu.push(a);
  imu.push(b);
  EXPECT_EQ(imu.pending(), 2u);
  ASSERT_EQ(imu.next(out), Status::Ok);
  EXPECT_EQ(out.time_s, 1.0);
  EXPECT_EQ(out.gyro_z_rad_s, 0.1);
  ASSERT_EQ(imu.next(out), Status::Ok);
  EXPECT_EQ(out.time_s, 2.0);
  EXPECT_EQ(imu.next(out), Status::Empty);
}

TEST(CsvImuReplay, HandyMapColumnsWithOptionalMagnetometer) {
  const std::string path =
      write_temp("imu_native.csv",
                 "time_s,gyro_z_rad_s,accel_x_m_s2,accel_y_m_s2,mag_x_ut,mag_y_ut\n"
                 "0.00,0.01,0.1,-0.2,20.5,-3.0\n"
                 "0.02,-0.5,0,0,,\n");
  CsvImuReplay imu;
  ASSERT_EQ(imu.open(path), Status::Ok) << imu.last_error();
  EXPECT_EQ(imu.format(), CsvImuReplay::Format::HandyMap);
  ImuSample s;
  ASSERT_EQ(imu.next(s), Status::Ok);
  EXPECT_DOUBLE_EQ(s.gyro_z_rad_s, 0.01);
  EXPECT_DOUBLE_EQ(s.accel_y_m_s2, -0.2);
  EXPECT_TRUE(s.has_mag);
  EXPECT_DOUBLE_EQ(s.mag_x_ut, 20.5);
  ASSERT_EQ(imu.next(s), Status::Ok);
  EXPECT_DOUBLE_EQ(s.time_s, 0.02);
  EXPECT_FALSE(s.has_mag);
  EXPECT_EQ(imu.next(s), Status::Empty);
}

TEST(CsvImuReplay, ErrorsNameTheFileAndLine) {
  CsvImuReplay imu;
  EXPECT_EQ(imu.open("/nonexistent/imu.csv"), Status::Invalid);
  EXPECT_NE(imu.last_error().find("/nonexistent/imu.csv"), std::string::npos);
  EXPECT_NE(imu.last_error().find(std::strerror(ENOENT)), std::string::npos);
  const std::string bad = write_temp("imu_bad.csv", "time_s,gyro_z_rad_s\n0,0.1\n0.1,abc\n");
  EXPECT_EQ(imu.open(bad), Status::BadLength);
  EXPECT_NE(imu.last_error().find(":3:"), std::string::npos) << imu.last_error();
  const std::string nocol = write_temp("imu_nocol.csv", "time_s,gyro\n0,0.1\n");
  EXPECT_EQ(imu.open(nocol), Status::Invalid);
  EXPECT_NE(imu.last_error().find("gyro_z_rad_s"), std::string::npos);
}

TEST(CsvImuReplay, RobotLocalizationAdapterAppliesTheMount) {
  // test1's mount: base_link -> imu_link yaw -pi/2, roll +pi/2. By hand, base_from_imu maps
  // imu x -> base -y, imu y -> base z, imu z -> base -x; so base z rate = imu wy.
  const ImuMount mount = ImuMount::from_ypr(-kPi / 2.0, 0.0, kPi / 2.0);
  const Eigen::Matrix3d expected = (Eigen::Matrix3d() << 0, 0, -1, -1, 0, 0, 0, 1, 0).finished();
  EXPECT_LT((mount.base_from_imu - expected).cwiseAbs().maxCoeff(), 1e-12);
  // An IMU whose base is yawed by 30 degrees: q_world_imu = Rz(30 deg) * base_from_imu.
  const Eigen::Quaterniond q(Eigen::AngleAxisd(kPi / 6.0, Eigen::Vector3d::UnitZ()) *
                             Eigen::Quaterniond(expected));
  char row[512];
  std::snprintf(row, sizeof row,
                "1.0,2.5,imu_link,%.12f,%.12f,%.12f,%.12f,0.1,0.2,0.3,1,2,3,"
                "0.01,0.02,0.03,0.004,0.005,0.006,0,0,0\n",
                q.x(), q.y(), q.z(), q.w());
  const std::string path = write_temp(
      "imu_rl.csv",
      std::string("bag_time,stamp,frame_id,qx,qy,qz,qw,wx,wy,wz,ax,ay,az,orient_var_x,"
                  "orient_var_y,orient_var_z,gyro_var_x,gyro_var_y,gyro_var_z,accel_var_x,"
                  "accel_var_y,accel_var_z\n") +
          row);
  CsvImuReplay imu;
  ASSERT_EQ(imu.open(path, mount), Status::Ok) << imu.last_error();
  EXPECT_EQ(imu.format(), CsvImuReplay::Format::RobotLocalization);
  ImuSample s;
  ASSERT_EQ(imu.next(s), Status::Ok);
  EXPECT_DOUBLE_EQ(s.time_s, 2.5);
  EXPECT_NEAR(s.gyro_z_rad_s, 0.2, 1e-12);
  EXPECT_NEAR(s.accel_x_m_s2, -3.0, 1e-12);  // base x = -imu z
  EXPECT_NEAR(s.accel_y_m_s2, -1.0, 1e-12);  // base y = -imu x
  EXPECT_NEAR(s.gyro_var_rad2_s2, 0.005, 1e-12);
  EXPECT_NEAR(s.heading_var_rad2, 0.02, 1e-12);
  ASSERT_TRUE(s.has_orientation);
  EXPECT_NEAR(yaw_rad(s.orientation_world_base), kPi / 6.0, 1e-9);
  EXPECT_NEAR(horizontal_fraction(s.orientation_world_base), 1.0, 1e-9);
}

TEST(Mpu9250, DecodeMatchesHandComputedScaling) {
  // accel x = +16384 (2 g range: 1 g), y = -8192 (-0.5 g), z = 0; temp raw 0 (21 degC);
  // gyro x = 131 * 4 = 524 at 250 dps (3.998 dps), y = -32768 (-250 dps), z = 0x0831 = 2097.
  const uint8_t burst[14] = {0x40, 0x00, 0xE0, 0x00, 0x00, 0x00, 0x00,
                             0x00, 0x02, 0x0C, 0x80, 0x00, 0x08, 0x31};
  const Mpu9250Reading r = mpu9250_decode(burst, 2, 250);
  const double d2r = kPi / 180.0;
  EXPECT_NEAR(r.accel_m_s2.x(), 9.80665, 1e-9);
  EXPECT_NEAR(r.accel_m_s2.y(), -0.5 * 9.80665, 1e-9);
  EXPECT_NEAR(r.temp_c, 21.0, 1e-12);
  EXPECT_NEAR(r.gyro_rad_s.x(), 524.0 / 131.072 * d2r, 1e-12);
  EXPECT_NEAR(r.gyro_rad_s.y(), -250.0 * d2r, 1e-12);
  EXPECT_NEAR(r.gyro_rad_s.z(), 2097.0 / 131.072 * d2r, 1e-12);
  // 16 g / 2000 dps ranges scale by 8.
  const Mpu9250Reading r16 = mpu9250_decode(burst, 16, 2000);
  EXPECT_NEAR(r16.accel_m_s2.x(), 8.0 * 9.80665, 1e-9);
  EXPECT_NEAR(r16.gyro_rad_s.y(), -2000.0 * d2r, 1e-12);
}

TEST(Mpu9250, MissingDeviceIsAClearError) {
  Mpu9250I2c imu;
  Mpu9250Config c;
  c.device = "/dev/i2c-99";
  EXPECT_EQ(imu.open(c), Status::Invalid);
  EXPECT_FALSE(imu.is_open());
  const std::string& e = imu.last_error();
  EXPECT_NE(e.find("/dev/i2c-99"), std::string::npos) << e;
  EXPECT_NE(e.find(std::strerror(ENOENT)), std::string::npos) << e;
  std::printf("[ I2C ] %s\n", e.c_str());
  ImuSample s;
  EXPECT_EQ(imu.next(s), Status::Invalid);
  c.gyro_range_dps = 300;
  EXPECT_EQ(imu.open(c), Status::Invalid);
  EXPECT_NE(imu.last_error().find("range"), std::string::npos);
}

}  // namespace
}  // namespace hm::fusion
