// GlobalMap::integrate_sonar against the map it updates (issue 14): free evidence stops at known
// obstacles and at walls met past the critical incidence, a no-echo clears only the axis band,
// and an echo's occupied evidence goes to the arc cells that explain it, so a wall seen from many
// poses comes out one or two cells thick.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "hm/bridge/mapping/global_map.hpp"

namespace hm::mapping {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kHalfAngle = 15.0 * kDeg;  // HC-SR04: 30 degree cone

SonarReading reading(double x, double y, double theta, double range, bool echo,
                     double half = kHalfAngle) {
  SonarReading r;
  r.x_m = x;
  r.y_m = y;
  r.theta_rad = theta;
  r.range_m = range;
  r.echo = echo;
  r.half_angle_rad = half;
  return r;
}

// A map whose sonar model expects exact ranges (the pings of these tests have no range noise).
MapConfig exact_sonar() {
  MapConfig cfg;
  cfg.sonar.range_sigma_frac = 0.0;
  return cfg;
}

TEST(SonarIntegration, FreeEvidenceOnlyInTheInnerConeAndTheArcSpansIt) {
  GlobalMap map;
  map.integrate_sonar(reading(0.025, 0.025, 0.0, 2.0, true, 0.25));
  auto at = [&](double r, double a) {
    return map.logodds(map.cell_of(0.025 + r * std::cos(a), 0.025 + r * std::sin(a)));
  };
  EXPECT_LT(at(1.0, 0.1), 0.0);  // inner cone: free
  EXPECT_EQ(at(1.0, 0.2), 0.0);  // outer cone: nothing
  EXPECT_GT(at(2.0, 0.2), 0.0);  // the arc spans the cone, strongest on the axis
  EXPECT_GT(std::max(at(2.05, 0.0), at(2.1, 0.0)), at(2.0, 0.2));
  EXPECT_LT(at(0.4, 0.0), at(1.2, 0.0));  // free evidence is strongest near the sensor
  EXPECT_EQ(at(2.3, 0.0), 0.0);           // beyond the echo
}

// A wall along y = 1.0 m (cells y = 20) with occupied evidence; a sensor below it looking along it
// at 10 degrees meets it at 80 degrees from its normal, where the HC-SR04's echo is lost.
class GrazedWall : public ::testing::TestWithParam<double> {
 protected:
  void SetUp() override {
    for (int32_t x = -20; x < 100; ++x) {
      map_.add_logodds(Cell{x, 20}, GetParam());
    }
  }
  void expect_wall_intact() const {
    for (int32_t x = -20; x < 100; ++x) {
      ASSERT_GE(map_.logodds(Cell{x, 20}), GetParam() - 1e-6) << "wall cell x = " << x;
      ASSERT_EQ(map_.logodds(Cell{x, 21}), 0.0) << "behind the wall, x = " << x;
    }
  }
  GlobalMap map_;
};

TEST_P(GrazedWall, SurvivesLongSpecularReadingsAndNoEchoes) {
  for (int i = 0; i < 50; ++i) {
    map_.integrate_sonar(reading(0.0, 0.8, 10.0 * kDeg, 3.5, true));  // echo from far along
    map_.integrate_sonar(reading(0.0, 0.8, 10.0 * kDeg, 0.0, false));
    map_.integrate_sonar(reading(0.5, 0.9, 5.0 * kDeg, 0.0, false));
  }
  expect_wall_intact();
  // The space between the sensor and the wall is still cleared.
  EXPECT_EQ(map_.cell_class(map_.cell_of(0.5, 0.85)), CellClass::Free);
}

// Occupied (P 0.73) and merely positive evidence (P 0.6, below the free-stop threshold, where the
// incidence rule alone protects it).
INSTANTIATE_TEST_SUITE_P(Evidence, GrazedWall, ::testing::Values(1.0, 0.4));

TEST(SonarIntegration, FreeRayStopsAtAnOccupiedCell) {
  GlobalMap map;
  const Cell obstacle = map.cell_of(1.0, 0.025);
  map.add_logodds(obstacle, 3.0);
  for (int i = 0; i < 20; ++i) {
    std::vector<double> behind;
    for (double r = 1.1; r < 1.9; r += 0.05) {
      behind.push_back(map.logodds(map.cell_of(0.025 + r, 0.025)));
    }
    const bool known = map.logodds(obstacle) >= logit(map.config().sonar.free_stop_prob);
    map.integrate_sonar(reading(0.025, 0.025, 0.0, 2.0, true));
    if (!known) {
      break;
    }
    size_t k = 0;
    for (double r = 1.1; r < 1.9; r += 0.05, ++k) {
      ASSERT_EQ(map.logodds(map.cell_of(0.025 + r, 0.025)), behind[k])
          << "reading " << i << " r " << r;
    }
    EXPECT_LT(map.logodds(map.cell_of(0.5, 0.025)), 0.0);
  }
}

TEST(SonarIntegration, NoEchoClearsOnlyTheAxisBand) {
  GlobalMap map;
  map.integrate_sonar(reading(0.025, 0.025, 0.0, 0.0, false));
  EXPECT_LT(map.logodds(map.cell_of(0.5, 0.025)), 0.0);
  EXPECT_LT(map.logodds(map.cell_of(1.2, 0.025)), 0.0);
  EXPECT_EQ(map.logodds(map.cell_of(1.0, 0.125)), 0.0);  // 10 cm off the axis, inside the cone
  EXPECT_EQ(map.logodds(map.cell_of(1.0, -0.075)), 0.0);
  EXPECT_EQ(map.logodds(map.cell_of(1.6, 0.025)), 0.0);  // beyond free_limit_m
  // Any occupied evidence on the band stops it, and is itself left alone.
  const Cell weak = map.cell_of(0.8, 0.025);
  map.add_logodds(weak, 0.1 - map.logodds(weak));
  const double beyond = map.logodds(map.cell_of(1.2, 0.025));
  for (int i = 0; i < 10; ++i) {
    map.integrate_sonar(reading(0.025, 0.025, 0.0, 0.0, false));
  }
  EXPECT_NEAR(map.logodds(weak), 0.1, 1e-6);
  EXPECT_EQ(map.logodds(map.cell_of(1.2, 0.025)), beyond);
}

// The arc of an echo from a wall across the beam (cells x = 21, face at 1.05 m) over confidently
// free cells in front of it (-3), with the wall known (+4) or itself free. Returns the largest
// rise of a free cell in front of the wall.
double free_arc_rise(bool wall_known) {
  GlobalMap map(exact_sonar());
  for (int32_t y = -10; y <= 10; ++y) {
    for (int32_t x = 10; x <= 21; ++x) {
      map.add_logodds(Cell{x, y}, (wall_known && x == 21) ? 4.0 : -3.0);
    }
  }
  map.integrate_sonar(reading(0.025, 0.025, 0.0, 1.025, true));
  double rise = 0.0;
  for (int32_t y = -10; y <= 10; ++y) {
    for (int32_t x = 10; x <= 20; ++x) {
      EXPECT_EQ(map.cell_class(Cell{x, y}), CellClass::Free) << x << "," << y;
      rise = std::max(rise, map.logodds(Cell{x, y}) + 3.0);
    }
    if (wall_known) {
      EXPECT_GE(map.logodds(Cell{21, y}), 4.0 - 1e-6);
    }
  }
  return rise;
}

TEST(SonarIntegration, AKnownWallExplainsTheEchoAwayFromFreeArcCells) {
  const double alone = free_arc_rise(false);
  const double explained = free_arc_rise(true);
  EXPECT_GT(alone, 0.2);  // nothing else explains the echo: the free cells are doubted
  EXPECT_LT(explained, 0.5 * alone);
}

// Like host_sim's HC-SR04: nine rays across the cone, a ray echoes only within 30 degrees of the
// wall's normal, the nearest echo wins. The wall is the half-plane beyond a line through (0, 2)
// at angle phi.
struct LineWall {
  double phi;
  double nx() const { return -std::sin(phi); }
  double ny() const { return std::cos(phi); }
  double signed_dist(double x, double y) const { return nx() * x + ny() * (y - 2.0); }  // > 0: wall
  SonarReading ping(double x, double y, double theta) const {
    double best = 0.0;
    bool echo = false;
    for (int k = 0; k < 9; ++k) {
      const double a = theta - kHalfAngle + 2.0 * kHalfAngle * k / 8.0;
      const double cn = std::cos(a) * nx() + std::sin(a) * ny();  // cos(incidence)
      if (cn < std::cos(30.0 * kDeg)) {
        continue;
      }
      const double d = -signed_dist(x, y) / cn;
      if (d > 0.0 && d < 4.0 && (!echo || d < best)) {
        best = d;
        echo = true;
      }
    }
    return reading(x, y, theta, best, echo);
  }
};

class AngledWall : public ::testing::TestWithParam<double> {};

TEST_P(AngledWall, ComesOutAtMostTwoCellsThickWithoutGaps) {
  const LineWall wall{GetParam() * kDeg};
  GlobalMap map(exact_sonar());
  const double tx = std::cos(wall.phi);
  const double ty = std::sin(wall.phi);
  const double normal = std::atan2(wall.ny(), wall.nx());
  for (double t = 0.0; t <= 3.0; t += 0.1) {
    for (double dist : {0.4, 0.7, 1.0, 1.5}) {
      const double x = tx * t - wall.nx() * dist;
      const double y = 2.0 + ty * t - wall.ny() * dist;
      for (double off : {-40.0, -20.0, 0.0, 20.0, 40.0}) {
        map.integrate_sonar(wall.ping(x, y, normal + off * kDeg));
      }
    }
  }
  const double res = map.resolution_m();
  int stations = 0;
  int thin = 0;
  int found = 0;
  for (double t = 0.8; t <= 2.2; t += res) {
    ++stations;
    // Occupied cells crossed by the wall's normal at t: their centres' signed distances from the
    // wall line should span at most two cells, none more than a cell in front of the line.
    double lo = 1e9;
    double hi = -1e9;
    for (double d = -6.0 * res; d <= 2.0 * res; d += 0.1 * res) {
      const Cell c = map.cell_of(tx * t + wall.nx() * d, 2.0 + ty * t + wall.ny() * d);
      if (map.cell_class(c) == CellClass::Occupied) {
        const Point2 p = map.centre_of(c);
        lo = std::min(lo, wall.signed_dist(p.x_m, p.y_m));
        hi = std::max(hi, wall.signed_dist(p.x_m, p.y_m));
      }
    }
    thin += (hi < lo || (lo > -1.0 * res && hi - lo <= 2.0 * res)) ? 1 : 0;
    found += (hi >= lo && lo <= res) ? 1 : 0;
  }
  EXPECT_GE(thin, int(0.9 * stations)) << "stations with a wall at most two cells thick";
  EXPECT_GE(found, int(0.9 * stations)) << "stations where the wall was found";
}

// A wall met at grazing incidence returns no echo: a reading taken before the wall was mapped
// clears through it (here the far wall at 2.5 m answers). Mapped later head-on, the wall then
// blocks only the readings after it; the re-render at the run's end knows it from the start.
TEST(SonarIntegration, RerenderKnowingWallsClosesTheLeakBehindAGrazedWall) {
  GlobalMap map;
  map.keep_readings(true);
  for (int i = 0; i < 8; ++i) map.integrate_sonar(reading(0.0, 0.8, 10.0 * kDeg, 2.5, true));
  for (int k = 0; k < 6; ++k) {
    for (double x = -0.2; x <= 2.6; x += 0.05) {
      map.integrate_sonar(reading(x, 0.3, 90.0 * kDeg, 0.7, true));
    }
  }
  const Cell behind = map.cell_of(1.5, 1.12);
  const Cell before = map.cell_of(0.6, 0.88);
  ASSERT_EQ(map.cell_class(map.cell_of(1.5, 1.02)), CellClass::Occupied) << "the wall is mapped";
  ASSERT_EQ(map.cell_class(behind), CellClass::Free) << "the scenario's leak";
  const size_t kept = map.kept_readings();
  EXPECT_EQ(kept, 8u + 6u * 57u);
  map.rerender_knowing_walls();
  EXPECT_NE(map.cell_class(behind), CellClass::Free) << "cleared behind a known wall";
  EXPECT_EQ(map.cell_class(before), CellClass::Free) << "the free floor before it stays";
  int wall = 0;
  for (double x = 0.0; x <= 2.4; x += 0.05) {
    wall += map.cell_class(map.cell_of(x, 1.02)) == CellClass::Occupied ? 1 : 0;
  }
  EXPECT_GE(wall, 45) << "the wall stays mapped";
  EXPECT_EQ(map.kept_readings(), kept) << "the re-render keeps the readings for another";
}

INSTANTIATE_TEST_SUITE_P(Angles, AngledWall, ::testing::Values(30.0, 45.0, 60.0));

}  // namespace
}  // namespace hm::mapping
