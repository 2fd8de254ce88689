// IMU, light and ground sensors, and the random source.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "hm/sim/floor_sensors.hpp"
#include "hm/sim/imu.hpp"
#include "hm/sim/rng.hpp"
#include "hm/sim/world.hpp"

using namespace hm::sim;

namespace {
World open_world() {
  return World(200, 200, 0.05, Pose2{}, std::vector<int16_t>(40000, 0));
}
}  // namespace

TEST(Rng, NormalHasUnitMomentsAndSeedsReproduce) {
  Rng r(2024);
  const int n = 200000;
  double s = 0, s2 = 0, s4 = 0;
  for (int i = 0; i < n; ++i) {
    const double z = r.normal();
    s += z;
    s2 += z * z;
    s4 += z * z * z * z;
  }
  EXPECT_NEAR(s / n, 0.0, 4.0 / std::sqrt(n));
  EXPECT_NEAR(s2 / n, 1.0, 0.015);
  EXPECT_NEAR(s4 / n, 3.0, 0.08);  // Gaussian kurtosis
  Rng a(5), b(5), c(6);
  for (int i = 0; i < 1000; ++i) {
    const double x = a.normal(), y = b.normal();
    ASSERT_EQ(0, std::memcmp(&x, &y, sizeof x));
  }
  EXPECT_NE(Rng(5).next_u64(), c.next_u64());
  // mt19937_64's 10000th output for the default seed 5489 is fixed by the C++ standard.
  Rng d(5489);
  uint64_t v = 0;
  for (int i = 0; i < 10000; ++i) v = d.next_u64();
  EXPECT_EQ(v, 9981545732273789042ull);
  // Streams are reproducible and distinct.
  EXPECT_EQ(Rng(1).stream(3).next_u64(), Rng(1).stream(3).next_u64());
  EXPECT_NE(Rng(1).stream(3).next_u64(), Rng(1).stream(4).next_u64());
}

TEST(Imu, GyroBiasNoiseAndRandomWalk) {
  const World w = open_world();
  ImuConfig cfg;
  cfg.gyro_bias_sigma_rad_s = 0.02;
  cfg.gyro_bias_rw_rad_s_sqrt_s = 0.0;
  cfg.gyro_noise_rad_s = 0.003;
  Imu imu(cfg, w, Rng(11));
  ImuTruth t;
  t.omega_rad_s = 0.5;
  const int n = 20000;
  double s = 0, s2 = 0;
  for (int i = 0; i < n; ++i) {
    t.pose.theta_rad = std::remainder(0.5 * 0.005 * i, 2.0 * 3.14159265358979323846);
    const double g =
        imu.gyro_z_rad_s(static_cast<uint64_t>(i) * 5000u, t) - 0.5 - imu.gyro_bias_rad_s();
    s += g;
    s2 += g * g;
  }
  EXPECT_NEAR(s / n, 0.0, 4 * 0.003 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(s2 / n), 0.003, 0.0002);
  EXPECT_NE(imu.gyro_bias_rad_s(), 0.0);
  // Random walk: across many IMUs the bias after T seconds spreads by rw * sqrt(T).
  cfg.gyro_bias_sigma_rad_s = 0.0;
  cfg.gyro_bias_rw_rad_s_sqrt_s = 0.001;
  double v = 0;
  const int m = 400;
  for (int k = 0; k < m; ++k) {
    Imu j(cfg, w, Rng(100 + static_cast<uint64_t>(k)));
    for (int i = 0; i <= 100; ++i) j.gyro_z_rad_s(static_cast<uint64_t>(i) * 100000u, t);  // 10 s
    v += j.gyro_bias_rad_s() * j.gyro_bias_rad_s();
  }
  EXPECT_NEAR(std::sqrt(v / m), 0.001 * std::sqrt(10.0), 0.15 * 0.001 * std::sqrt(10.0));
}

TEST(Imu, GyroSeesRotationBetweenSamples) {
  // A gyro's low-pass output is the mean rate since its last sample: a heading jump between two
  // samples (a wheel slipping in one physics step) shows up in full even though the rate at the
  // sampling instant is zero.
  const World w = open_world();
  ImuConfig cfg;
  cfg.gyro_bias_sigma_rad_s = 0.0;
  cfg.gyro_bias_rw_rad_s_sqrt_s = 0.0;
  cfg.gyro_noise_rad_s = 0.0;
  Imu imu(cfg, w, Rng(5));
  ImuTruth t;
  t.omega_rad_s = 0.0;
  imu.gyro_z_rad_s(0, t);
  t.pose.theta_rad = 3.1;  // crosses +pi on the next step: the rate must not see a 2 pi jump
  EXPECT_NEAR(imu.gyro_z_rad_s(5000, t), 3.1 / 0.005, 1e-6);
  t.pose.theta_rad = -3.1;
  EXPECT_NEAR(imu.gyro_z_rad_s(10000, t), (2.0 * 3.14159265358979323846 - 6.2) / 0.005, 1e-6);
}

TEST(Imu, AccelAndMagnetometerInDisturbedField) {
  const World w = open_world();
  ImuConfig cfg;
  cfg.accel_noise_m_s2 = 0.0;
  cfg.accel_bias_sigma_m_s2 = 0.0;
  cfg.mag_noise_ut = 0.0;
  Imu imu(cfg, w, Rng(3));
  ImuTruth t;
  t.v_m_s = 0.4;
  t.omega_rad_s = 0.5;
  t.a_forward_m_s2 = 0.2;
  const Vec3 a = imu.accel_m_s2(t);
  EXPECT_DOUBLE_EQ(a.x, 0.2);
  EXPECT_DOUBLE_EQ(a.y, 0.2);  // v * omega
  EXPECT_DOUBLE_EQ(a.z, 9.80665);
  // Body-frame field is the world field rotated by -heading.
  t.pose = Pose2{3.0, 4.0, 0.7};
  const Vec3 f = imu.field_world_ut(3.0, 4.0);
  const Vec3 m = imu.mag_ut(t);
  EXPECT_NEAR(m.x, std::cos(0.7) * f.x + std::sin(0.7) * f.y, 1e-12);
  EXPECT_NEAR(m.y, -std::sin(0.7) * f.x + std::cos(0.7) * f.y, 1e-12);
  // The disturbance varies over the room: heading of the field differs by several degrees.
  double lo = 1e9, hi = -1e9;
  for (double x = 0.5; x < 10.0; x += 0.5)
    for (double y = 0.5; y < 10.0; y += 0.5) {
      const Vec3 g = imu.field_world_ut(x, y);
      const double h = std::atan2(g.y, g.x);
      lo = std::min(lo, h);
      hi = std::max(hi, h);
    }
  EXPECT_GT(hi - lo, 10.0 * M_PI / 180.0);
  cfg.disturbance_sources = 0;
  Imu clean(cfg, w, Rng(3));
  const Vec3 e = clean.field_world_ut(7.0, 2.0);
  EXPECT_NEAR(std::atan2(e.y, e.x), M_PI / 2, 1e-12) << "north along +y";
  EXPECT_NEAR(std::hypot(e.x, e.y), 20.0, 1e-12);
}

TEST(LightSensor, InverseSquareAndShadow) {
  World w = open_world();
  w.set_lights({LightSource{5.0, 5.0, 0.0, 100.0}});
  LightSensorConfig cfg;
  cfg.ambient_lux = 0.0;
  cfg.noise_frac = 0.0;
  LightSensor s(cfg, SensorMount{0.0, 0.0, 0.0}, Rng(1));
  const double e1 = s.lux(w, Pose2{4.0, 5.0, 0.0});
  const double e2 = s.lux(w, Pose2{3.0, 5.0, 0.0});
  EXPECT_NEAR(e1, 100.0, 1e-9);
  EXPECT_NEAR(e1 / e2, 4.0, 1e-9);
  // 45 degrees off axis: cosine factor.
  EXPECT_NEAR(s.lux(w, Pose2{4.0, 4.0, 0.0}), 100.0 * std::cos(M_PI / 4) / 2.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.lux(w, Pose2{4.0, 5.0, M_PI}), 0.0) << "facing away";
  // Inverted 8-bit reading: brighter reads lower.
  EXPECT_LT(s.read(w, Pose2{4.5, 5.0, 0.0}), s.read(w, Pose2{3.0, 5.0, 0.0}));
  // A wall between sensor and light blocks it.
  std::vector<int16_t> c(40000, 0);
  for (int iy = 0; iy < 200; ++iy) c[static_cast<size_t>(iy * 200 + 90)] = 100;  // x 4.5..4.55
  World walled(200, 200, 0.05, Pose2{}, c);
  walled.set_lights(w.lights());
  EXPECT_DOUBLE_EQ(s.lux(walled, Pose2{4.0, 5.0, 0.0}), 0.0);
}

TEST(GroundSensor, SeesTape) {
  World w = open_world();
  w.set_tapes({TapeLine{1.0, 2.0, 4.0, 2.0, 0.02}});
  GroundSensorConfig cfg;
  cfg.noise = 0.0;
  GroundSensor g(cfg, SensorMount{0.05, 0.0, 0.0}, Rng(1));
  EXPECT_DOUBLE_EQ(g.reflectance(w, Pose2{2.0, 1.995, M_PI / 2}), 0.8) << "sensor at y 2.045";
  EXPECT_DOUBLE_EQ(g.reflectance(w, Pose2{2.0, 1.955, M_PI / 2}), 0.1) << "sensor at y 2.005";
  EXPECT_DOUBLE_EQ(g.reflectance(w, Pose2{4.2, 1.95, M_PI / 2}), 0.8) << "past the end";
  EXPECT_EQ(g.read(w, Pose2{2.0, 1.955, M_PI / 2}), 230);  // 255 * 0.9 = 229.5 -> 230
}
