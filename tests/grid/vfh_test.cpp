// VFH: region table against double precision, histogram and smoothing against brute force,
// VFH+ hysteresis rule, valley choice on canned grids, speed reduction; sonar-ring obstacle
// classification.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "hm/core/grid.hpp"
#include "hm/core/obstacle.hpp"
#include "hm/core/vfh.hpp"

namespace {

constexpr int R = hm::kVfhRadiusCells;
constexpr int N = hm::kVfhSectors;
using VGrid = hm::Grid<96, 96>;

TEST(VfhTable, SectorAndWeightMatchDoublePrecision) {
  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R - 1; dx <= R + 1; ++dx) {
      uint8_t sector = 0, weight = 0;
      hm::vfh_cell_entry(int8_t(dx), int8_t(dy), sector, weight);
      const int d2 = dx * dx + dy * dy;
      if (d2 == 0 || d2 > R * R) {
        EXPECT_EQ(weight, 0) << dx << "," << dy;
        continue;
      }
      double a = std::atan2(double(dy), double(dx));
      if (a < 0) a += 2 * M_PI;
      const double pos = a * N / (2 * M_PI);
      const double frac = pos - std::floor(pos);
      if (frac > 1e-6 && frac < 1 - 1e-6) {
        EXPECT_EQ(sector, int(std::floor(pos)) % N) << dx << "," << dy;
      } else {
        EXPECT_EQ(sector, int(std::lround(pos)) % N) << "boundary " << dx << "," << dy;
      }
      const double w = hm::kVfhA - hm::kVfhB * std::sqrt(double(d2));
      EXPECT_NEAR(weight, std::max(0.0, w), 1.0) << dx << "," << dy;
    }
}

// Brute-force histogram of the region around (rx, ry) with the same table entries.
std::vector<uint32_t> reference_histogram(const hm::GridView& g, int rx, int ry) {
  std::vector<uint32_t> h(N, 0);
  const uint32_t cap = 65535u / ((hm::kVfhSmoothL + 1u) * (hm::kVfhSmoothL + 1u));
  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx) {
      const uint8_t c = hm::count_from_code(g.code_at(int16_t(rx + dx), int16_t(ry + dy)));
      if (c == 0) continue;
      uint8_t s = 0, w = 0;
      hm::vfh_cell_entry(int8_t(dx), int8_t(dy), s, w);
      h[s] = std::min<uint32_t>(cap, h[s] + ((uint32_t(c) * c * w) >> hm::kVfhMagShift));
    }
  return h;
}

TEST(Vfh, HistogramSmoothingAndHysteresisAgainstBruteForce) {
  VGrid grid(-48, -48);
  hm::GridView& g = grid.view();
  hm::Vfh vfh;
  std::mt19937 rng(9);
  std::vector<bool> prev(N, false);
  const hm::VfhParams p = hm::kDefaultVfhParams;
  for (int round = 0; round < 60; ++round) {
    g.clear();
    const int n_obst = int(rng() % 60);
    for (int i = 0; i < n_obst; ++i)
      g.set_code(int16_t(int(rng() % 41) - 20), int16_t(int(rng() % 41) - 20), uint8_t(rng() % 16));
    hm::VfhResult out{};
    const int rx = int(rng() % 9) - 4, ry = int(rng() % 9) - 4;
    const hm::Status st =
        vfh.evaluate(g, int16_t(rx), int16_t(ry), hm::bam16_t(rng()), hm::bam16_t(rng()), p, out);
    ASSERT_TRUE(st == hm::Status::Ok || st == hm::Status::Full);
    const auto ref = reference_histogram(g, rx, ry);
    for (int k = 0; k < N; ++k) ASSERT_EQ(vfh.histogram()[k], ref[size_t(k)]) << "sector " << k;
    const int l = hm::kVfhSmoothL;
    for (int k = 0; k < N; ++k) {
      uint32_t sum = 0;
      for (int j = -l; j <= l; ++j)
        sum += uint32_t(l + 1 - std::abs(j)) * ref[size_t((k + j + N) % N)];
      ASSERT_EQ(vfh.smoothed()[k], sum) << "sector " << k;
      const bool expect_blocked = sum > p.tau_high || (sum >= p.tau_low && prev[size_t(k)]);
      ASSERT_EQ(vfh.blocked(uint8_t(k)), expect_blocked) << "sector " << k;
      prev[size_t(k)] = expect_blocked;
    }
  }
}

// A wall of certain cells across the robot's path with a gap.
void wall(hm::GridView& g, int x, int y_from, int y_to, uint8_t count) {
  for (int y = y_from; y <= y_to; ++y)
    g.set_code(int16_t(x), int16_t(y), hm::code_from_count(count));
}

double deg_of(hm::bam16_t a) {
  return a * 360.0 / 65536.0;
}

TEST(Vfh, FreeTargetIsTakenAsIsAtFullSpeed) {
  VGrid grid(-48, -48);
  hm::Vfh vfh;
  hm::VfhResult out{};
  ASSERT_EQ(vfh.evaluate(grid.view(), 0, 0, 12345, 12000, hm::kDefaultVfhParams, out),
            hm::Status::Ok);
  EXPECT_EQ(out.steer_bam, 12345);
  EXPECT_EQ(out.speed_mm_s, hm::kDefaultVfhParams.v_max_mm_s);
}

TEST(Vfh, SteersIntoTheGapOfAWall) {
  VGrid grid(-48, -48);
  hm::GridView& g = grid.view();
  // Wall 8 cells ahead (east) from y = -16 to 3: everything else is free, so the one valley's
  // border nearest the target is at ~25..35 deg and VFH steers s_max/2 sectors inside it.
  wall(g, 8, -16, 3, hm::kGridCeiling);
  hm::Vfh vfh;
  hm::VfhResult out{};
  ASSERT_EQ(vfh.evaluate(g, 0, 0, 0, 0, hm::kDefaultVfhParams, out), hm::Status::Ok);
  const double d = deg_of(out.steer_bam);
  EXPECT_GT(d, 40.0) << "clear of the wall";
  EXPECT_LT(d, 100.0) << "on the side of the valley nearest the target";
  EXPECT_TRUE(vfh.blocked(hm::vfh_sector_of(0)));
  EXPECT_FALSE(vfh.blocked(out.sector));
  EXPECT_LT(out.speed_mm_s, hm::kDefaultVfhParams.v_max_mm_s) << "slower with the wall ahead";
}

TEST(Vfh, PicksTheValleyNearestTheTarget) {
  VGrid grid(-48, -48);
  hm::GridView& g = grid.view();
  // Enclosure with two 60-degree openings (narrow valleys once smoothed): west and south-east.
  for (int a = 0; a < 360; a += 2) {
    const bool west = a > 150 && a < 210;
    const bool south_east = a > 285 && a < 345;
    if (west || south_east) continue;
    const double r = 10.0;
    g.set_code(int16_t(std::lround(r * std::cos(a * M_PI / 180))),
               int16_t(std::lround(r * std::sin(a * M_PI / 180))),
               hm::code_from_count(hm::kGridCeiling));
  }
  hm::Vfh vfh;
  hm::VfhResult out{};
  ASSERT_EQ(vfh.evaluate(g, 0, 0, hm::bam_from_deg(290), hm::bam_from_deg(290),
                         hm::kDefaultVfhParams, out),
            hm::Status::Ok);
  EXPECT_NEAR(deg_of(out.steer_bam), 315.0, 12.0);
  vfh.reset();
  ASSERT_EQ(vfh.evaluate(g, 0, 0, hm::bam_from_deg(100), hm::bam_from_deg(100),
                         hm::kDefaultVfhParams, out),
            hm::Status::Ok);
  EXPECT_NEAR(deg_of(out.steer_bam), 180.0, 12.0);
}

TEST(Vfh, AllBlockedStops) {
  VGrid grid(-48, -48);
  hm::GridView& g = grid.view();
  for (int a = 0; a < 360; a += 2)
    g.set_code(int16_t(std::lround(5 * std::cos(a * M_PI / 180))),
               int16_t(std::lround(5 * std::sin(a * M_PI / 180))),
               hm::code_from_count(hm::kGridCeiling));
  hm::Vfh vfh;
  hm::VfhResult out{};
  EXPECT_EQ(vfh.evaluate(g, 0, 0, 0, 777, hm::kDefaultVfhParams, out), hm::Status::Full);
  EXPECT_EQ(out.speed_mm_s, 0);
  EXPECT_EQ(out.steer_bam, 777);
}

TEST(Vfh, RegionMustBeInsideTheWindow) {
  VGrid grid(-48, -48);
  hm::Vfh vfh;
  hm::VfhResult out{};
  EXPECT_EQ(vfh.evaluate(grid.view(), 40, 0, 0, 0, hm::kDefaultVfhParams, out),
            hm::Status::OutOfWindow);
}

TEST(Obstacles, LabStatesFromTheRing) {
  hm::SonarMount mounts[8];
  for (uint8_t i = 0; i < 8; ++i) mounts[i] = hm::make_sonar_mount(0, 0, hm::bam16_t(i * 8192u));
  const hm::ObstacleThresholds t = hm::kDefaultObstacleThresholds;
  struct Case {
    int sensor;
    uint16_t range;
    hm::ObstacleSummary want;
  };
  const Case cases[] = {
      {-1, 0, hm::ObstacleSummary::Clear},     {0, 200, hm::ObstacleSummary::FrontClose},
      {0, 600, hm::ObstacleSummary::FrontFar}, {1, 250, hm::ObstacleSummary::LeftClose},
      {2, 700, hm::ObstacleSummary::LeftFar},  {7, 100, hm::ObstacleSummary::RightClose},
      {6, 800, hm::ObstacleSummary::RightFar}, {4, 100, hm::ObstacleSummary::Clear},
      {0, 801, hm::ObstacleSummary::Clear},    {3, 100, hm::ObstacleSummary::LeftClose}};
  for (const auto& c : cases) {
    hm::RangeSample r[8];
    for (auto& s : r) s = {0, hm::Status::NoEcho};
    if (c.sensor >= 0) r[c.sensor] = {c.range, hm::Status::Ok};
    EXPECT_EQ(hm::summarize_obstacles(hm::classify_obstacles(mounts, r, 8, t)), c.want)
        << "sensor " << c.sensor << " range " << c.range;
  }
  hm::RangeSample r[8];
  for (auto& s : r) s = {1000, hm::Status::Ok};
  r[0] = {500, hm::Status::Ok};
  r[7] = {200, hm::Status::Ok};
  r[2] = {100, hm::Status::Invalid};
  const hm::ObstacleState st = hm::classify_obstacles(mounts, r, 8, t);
  EXPECT_EQ(st.front, hm::ObstacleLevel::Far);
  EXPECT_EQ(st.right, hm::ObstacleLevel::Close);
  EXPECT_EQ(st.left, hm::ObstacleLevel::Clear) << "invalid readings count as clear";
  EXPECT_EQ(st.right_mm, 200);
  EXPECT_EQ(hm::summarize_obstacles(st), hm::ObstacleSummary::RightClose) << "close before far";
}

}  // namespace
