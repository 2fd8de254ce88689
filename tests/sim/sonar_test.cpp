// HC-SR04 model: cone, specular incidence, noise statistics, range limits, echo time, crosstalk.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "hm/sim/sonar.hpp"
#include "hm/sim/world.hpp"

using hm::sim::Pose2;
using hm::sim::Rng;
using hm::sim::SonarBank;
using hm::sim::SonarConfig;
using hm::sim::SonarModel;
using hm::sim::SonarMount;
using hm::sim::SonarReading;
using hm::sim::World;

namespace {

constexpr double kDeg = M_PI / 180.0;

// An empty 10 x 10 m world of 1 cm cells (the border is 5 m from the centre: beyond max range).
std::vector<int16_t> empty_cells() {
  return std::vector<int16_t>(1000 * 1000, 0);
}

void fill(std::vector<int16_t>& c, double x0, double y0, double x1, double y1) {
  for (int iy = static_cast<int>(std::lround(y0 * 100)); iy < std::lround(y1 * 100); ++iy)
    for (int ix = static_cast<int>(std::lround(x0 * 100)); ix < std::lround(x1 * 100); ++ix)
      c[static_cast<size_t>(iy * 1000 + ix)] = 100;
}

World world_with(std::vector<int16_t> c) {
  return World(1000, 1000, 0.01, Pose2{}, std::move(c));
}

SonarConfig noiseless() {
  SonarConfig c;
  c.noise_frac = 0.0;
  return c;
}

}  // namespace

TEST(Sonar, SpeedOfSoundAndEchoTime) {
  EXPECT_NEAR(hm::sim::speed_of_sound_m_s(0.0), 331.3, 1e-12);
  EXPECT_NEAR(hm::sim::speed_of_sound_m_s(20.0), 343.21, 0.01);  // textbook value
  SonarModel m(noiseless(), Rng(1));
  // 2 m at 20 C: 4 m / 343.2146 m/s = 11654.52 us, rounded to the nearest us.
  EXPECT_EQ(m.echo_us_for(2.0), 11655u);
}

TEST(Sonar, ConeDetectsOffAxisPostOnlyWithinHalfAngle) {
  // A 10 cm post 1.5 m away, its centre at bearing b from the sensor axis; cone 30 degrees full.
  for (double bearing_deg : {0.0, 8.0, 12.0, -12.0, 20.0, -25.0}) {
    std::vector<int16_t> c = empty_cells();
    const double px = 5.0 + 1.5 * std::cos(bearing_deg * kDeg);
    const double py = 5.0 + 1.5 * std::sin(bearing_deg * kDeg);
    fill(c, px - 0.05, py - 0.05, px + 0.05, py + 0.05);
    const World w = world_with(c);
    SonarModel m(noiseless(), Rng(7));
    const SonarReading r = m.ping(w, Pose2{5.0, 5.0, 0.0});
    // The post's near edge (half-width 5 cm) reaches into the cone up to about 15 + 1.9 degrees.
    const bool inside = std::fabs(bearing_deg) <= 15.0;
    EXPECT_EQ(r.echo, inside) << "bearing " << bearing_deg;
    if (inside) {
      EXPECT_NEAR(r.range_m, 1.45, 0.03) << "bearing " << bearing_deg;
      EXPECT_EQ(r.echo_us, m.echo_us_for(r.range_m));
    } else {
      EXPECT_EQ(r.echo_us, 38000u) << "timeout pulse";
    }
  }
}

TEST(Sonar, GrazingWallGivesNoEchoFacingWallDoes) {
  // A long wall along y = 6 m (its face at y = 6.0), the sensor 1 m below it.
  std::vector<int16_t> c = empty_cells();
  fill(c, 0.0, 6.0, 10.0, 6.2);
  const World w = world_with(c);
  SonarModel m(noiseless(), Rng(3));
  // Axis tilted from the wall normal by a: rays cover a +- 15 deg; critical angle 30 deg.
  struct Case {
    double tilt_deg;
    bool echo;
  };
  for (const Case& k : {Case{0, true}, Case{10, true}, Case{40, true}, Case{44, true},
                        Case{46, false}, Case{60, false}, Case{80, false}}) {
    const double heading = (90.0 - k.tilt_deg) * kDeg;
    const SonarReading r = m.ping(w, Pose2{5.0, 5.0, heading});
    EXPECT_EQ(r.echo, k.echo) << "tilt " << k.tilt_deg;
    if (k.echo) {
      // Nearest echoing ray: the one closest to the normal, within the critical angle.
      const double lo = std::max(0.0, k.tilt_deg - 15.0);
      EXPECT_NEAR(r.range_m, 1.0 / std::cos(lo * kDeg), 0.02) << "tilt " << k.tilt_deg;
      EXPECT_LE(r.incidence_rad, 30.0 * kDeg + 1e-9);
    }
  }
  // The same grazing geometry sees a box corner facing the sensor inside the cone.
  fill(c, 6.1, 5.5, 6.4, 6.0);
  const World w2 = world_with(c);
  const SonarReading r = m.ping(w2, Pose2{5.0, 5.0, 20.0 * kDeg});
  EXPECT_TRUE(r.echo) << "the box face at x = 6.1 faces the sensor";
  EXPECT_FALSE(m.ping(w, Pose2{5.0, 5.0, 20.0 * kDeg}).echo) << "without the box: grazing";
}

TEST(Sonar, NoiseIsThreePercentOfRange) {
  std::vector<int16_t> c = empty_cells();
  fill(c, 7.0, 0.0, 7.2, 10.0);  // wall face at x = 7.0, 2 m ahead
  const World w = world_with(c);
  SonarModel m(SonarConfig{}, Rng(12345));
  const int n = 10000;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const SonarReading r = m.ping(w, Pose2{5.0, 5.0, 0.0});
    ASSERT_TRUE(r.echo);
    ASSERT_NEAR(r.true_range_m, 2.0, 1e-9);
    sum += r.range_m;
    sum2 += r.range_m * r.range_m;
  }
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  // Mean within 3 standard errors (0.06 / sqrt(10000) = 0.0006 m); sd within +-5 % of 0.06 m
  // (its standard error is 0.06 / sqrt(2 n) = 0.00042 m).
  EXPECT_NEAR(mean, 2.0, 3 * 0.06 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.06, 0.003);
}

TEST(Sonar, RangeLimits) {
  SonarConfig cfg = noiseless();
  std::vector<int16_t> c = empty_cells();
  fill(c, 5.01, 4.0, 5.2, 6.0);  // 1 cm ahead
  SonarModel m(cfg, Rng(1));
  const SonarReading near = m.ping(world_with(c), Pose2{5.0, 5.0, 0.0});
  ASSERT_TRUE(near.echo);
  EXPECT_DOUBLE_EQ(near.range_m, 0.02) << "closer than 2 cm reads 2 cm";
  std::vector<int16_t> far = empty_cells();
  fill(far, 0.0, 0.0, 0.5, 10.0);  // face at x = 0.5: 4.5 m behind... seen facing -x
  const SonarReading r = m.ping(world_with(far), Pose2{5.0, 5.0, M_PI});
  EXPECT_FALSE(r.echo) << "4.5 m is beyond 4 m";
  EXPECT_EQ(r.echo_us, cfg.timeout_us);
  const SonarReading r2 = m.ping(world_with(far), Pose2{4.4, 5.0, M_PI});
  EXPECT_TRUE(r2.echo) << "3.9 m is within range";
}

TEST(Sonar, CrosstalkFromNeighbourThatFiredJustBefore) {
  std::vector<int16_t> c = empty_cells();
  fill(c, 5.5, 0.0, 5.7, 10.0);  // wall 0.5 m ahead of the front sensor
  const World w = world_with(c);
  const std::vector<SonarMount> mounts = {
      {0.0, 0.0, 0.0, false}, {0.0, 0.0, 90.0 * kDeg, false}, {0.0, 0.0, 45.0 * kDeg, false}};
  for (bool enabled : {false, true}) {
    SonarConfig cfg = noiseless();
    cfg.crosstalk = enabled;
    cfg.crosstalk_max_sep_deg = 50.0;
    SonarBank bank(cfg, mounts, Rng(9));
    const Pose2 robot{5.0, 5.0, 0.0};
    const SonarReading front = bank.fire(0, 100000, w, robot);
    ASSERT_TRUE(front.echo);
    // Sensor 1 looks along the wall (90 degrees away): never crosstalk, no echo of its own.
    const SonarReading side = bank.fire(1, 101000, w, robot);
    EXPECT_FALSE(side.echo);
    // Sensor 2 (45 degrees, a neighbour) fires 1 ms after the front one: it hears the front echo.
    const SonarReading diag = bank.fire(2, 101000, w, robot);
    if (enabled) {
      ASSERT_TRUE(diag.echo);
      EXPECT_TRUE(diag.crosstalk);
      EXPECT_EQ(diag.echo_us, front.echo_us - 1000u);
    } else {
      EXPECT_FALSE(diag.crosstalk);
    }
    // Fired long after (beyond the window): its own reading again.
    const SonarReading later = bank.fire(2, 200000, w, robot);
    EXPECT_FALSE(later.crosstalk);
  }
}

TEST(Sonar, SameSeedSameSamplesDifferentSeedDifferent) {
  std::vector<int16_t> c = empty_cells();
  fill(c, 6.0, 0.0, 6.2, 10.0);
  const World w = world_with(c);
  auto run = [&](uint64_t seed) {
    SonarModel m(SonarConfig{}, Rng(seed));
    std::vector<uint32_t> out;
    for (int i = 0; i < 200; ++i) out.push_back(m.ping(w, Pose2{5.0, 5.0, 0.1 * i}).echo_us);
    return out;
  };
  EXPECT_EQ(run(42), run(42));
  EXPECT_NE(run(42), run(43));
}

TEST(Sonar, SlantedRasterWallNormalIsPerpendicular) {
  // Walls rasterised along lines through (3, 4) at angle a, thick (a half plane) and thin (about
  // one cell): the estimated normal at the hit must be within 8 degrees of the true one,
  // (sin a, -cos a), pointing back into free space, for every wall angle.
  for (bool thin : {false, true})
    for (double deg = 0.0; deg < 90.0; deg += 7.5) {
      const double a = deg * kDeg;
      std::vector<int16_t> c(600 * 600, 0);  // 6 x 6 m
      for (int iy = 0; iy < 600; ++iy)
        for (int ix = 0; ix < 600; ++ix) {
          const double d =
              -std::sin(a) * ((ix + 0.5) * 0.01 - 3.0) + std::cos(a) * ((iy + 0.5) * 0.01 - 4.0);
          if (d > 0 && (!thin || d < 0.012)) c[static_cast<size_t>(iy * 600 + ix)] = 100;
        }
      const World w(600, 600, 0.01, Pose2{}, c);
      for (double off : {-0.5, 0.0, 0.5}) {
        // 2 m in front of the wall along its normal, shifted by `off` along it.
        const double sx = 3.0 + 2.0 * std::sin(a) + off * std::cos(a);
        const double sy = 4.0 - 2.0 * std::cos(a) + off * std::sin(a);
        const auto h = w.raycast(sx, sy, a + M_PI / 2, 4.0);
        ASSERT_TRUE(h.hit) << (thin ? "thin" : "thick") << " " << deg << " off " << off;
        ASSERT_GT(h.ix, 0);
        const double err =
            std::acos(std::min(1.0, h.normal_x * std::sin(a) - h.normal_y * std::cos(a)));
        EXPECT_LT(err, 8.0 * kDeg) << (thin ? "thin" : "thick") << " wall at " << deg << " deg";
      }
    }
}

TEST(Sonar, ThesisRoomRangesFromStart) {
  const std::string yaml = std::string(HM_SHARED_DIR) + "/worlds/thesis_room.yaml";
  if (!std::ifstream(yaml)) GTEST_SKIP() << "no " << yaml;
  const World w = hm::sim::load_world(yaml);
  // Facing the near wall (-y) from the start: the wall's inner face is 8 cm from the image edge.
  SonarModel m(noiseless(), Rng(1));
  const Pose2 s{w.start()->x_m, w.start()->y_m, -M_PI / 2};
  const SonarReading r = m.ping(w, s);
  ASSERT_TRUE(r.echo);
  // Reference from the pixels: first occupied cell straight below the start.
  int ix, iy;
  ASSERT_TRUE(w.cell_of(s.x_m, s.y_m, ix, iy));
  int k = iy;
  while (k >= 0 && w.cell(ix, k) != 100) --k;
  EXPECT_NEAR(r.range_m, s.y_m - (k + 1) * w.resolution_m(), 0.011);
}
