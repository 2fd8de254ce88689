// Sonar rays: exact cells against an independent line walker in all octants (with torus wraps
// and window clipping), the reciprocal cell conversion, the sonar model's geometry against
// double precision, and rejection of invalid readings.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "hm/core/grid.hpp"
#include "hm/core/sonar_ray.hpp"

namespace {

constexpr int W = 40, H = 30;
using TestGrid = hm::Grid<W, H>;
using Cell = std::pair<int, int>;

// Independent walker of the documented line rule: cell k at major offset k, minor offset
// floor((k dm + floor(dM/2)) / dM); walking stops at the first cell outside the window.
std::vector<Cell> reference_line(int x0, int y0, int x1, int y1, int ox, int oy) {
  const int dx = x1 - x0, dy = y1 - y0;
  const int adx = std::abs(dx), ady = std::abs(dy);
  const int sx = dx < 0 ? -1 : 1, sy = dy < 0 ? -1 : 1;
  const bool xm = adx >= ady;
  const int dM = xm ? adx : ady, dm = xm ? ady : adx;
  std::vector<Cell> out;
  for (int k = 0; k <= dM; ++k) {
    const int minor = dM == 0 ? 0 : (k * dm + dM / 2) / dM;
    const int x = x0 + sx * (xm ? k : minor);
    const int y = y0 + sy * (xm ? minor : k);
    if (x < ox || x >= ox + W || y < oy || y >= oy + H) break;
    out.push_back({x, y});
  }
  return out;
}

hm::Status no_sink(void*, const hm::EvictedStrip&) { return hm::Status::Ok; }

// Fills the window with random codes and returns them.
std::map<Cell, uint8_t> randomize(hm::GridView& g, std::mt19937& rng) {
  std::map<Cell, uint8_t> m;
  for (int y = g.origin_y(); y < g.origin_y() + H; ++y)
    for (int x = g.origin_x(); x < g.origin_x() + W; ++x) {
      const uint8_t c = uint8_t(rng() % 16);
      g.set_code(int16_t(x), int16_t(y), c);
      m[{x, y}] = c;
    }
  return m;
}

void check_ray(hm::GridView& g, std::mt19937& rng, int x0, int y0, int x1, int y1, hm::RayEnd end) {
  auto before = randomize(g, rng);
  uint16_t cells = 0;
  ASSERT_EQ(hm::ray_update(g, int16_t(x0), int16_t(y0), int16_t(x1), int16_t(y1), end, &cells), hm::Status::Ok);
  const auto line = reference_line(x0, y0, x1, y1, g.origin_x(), g.origin_y());
  const bool reached = !line.empty() && line.back() == Cell{x1, y1};
  auto expect = before;
  for (size_t i = 0; i < line.size(); ++i) {
    const bool hit = end == hm::RayEnd::Hit && reached && i + 1 == line.size();
    uint8_t& c = expect[line[i]];
    c = hit ? hm::himm_inc(c) : hm::himm_dec(c);
  }
  EXPECT_EQ(cells, line.size()) << x0 << "," << y0 << " -> " << x1 << "," << y1;
  for (const auto& [cell, code] : expect) {
    ASSERT_EQ(g.code_at(int16_t(cell.first), int16_t(cell.second)), code)
        << "cell " << cell.first << "," << cell.second << " ray " << x0 << "," << y0 << " -> " << x1 << "," << y1
        << " origin " << g.origin_x() << "," << g.origin_y();
  }
}

TEST(SonarRay, ExactCellsInAllOctants) {
  TestGrid grid(0, 0);
  hm::GridView& g = grid.view();
  std::mt19937 rng(3);
  // Octant representatives (including the axes and diagonals), from the window centre.
  const int cx = 20, cy = 15;
  const std::vector<Cell> ends = {{9, 3},  {3, 9},   {-3, 9}, {-9, 3}, {-9, -3}, {-3, -9}, {3, -9}, {9, -3},
                                  {9, 0},  {0, 9},   {-9, 0}, {0, -9}, {7, 7},   {-7, 7},  {-7, -7}, {7, -7},
                                  {12, 1}, {1, -12}, {0, 0},  {1, 0},  {2, 1},   {-1, 2}};
  for (const auto& e : ends)
    for (auto end : {hm::RayEnd::Hit, hm::RayEnd::Free}) check_ray(g, rng, cx, cy, cx + e.first, cy + e.second, end);
}

TEST(SonarRay, RandomRaysAcrossTorusWrapsAndClipping) {
  TestGrid grid(0, 0);
  hm::GridView& g = grid.view();
  std::mt19937 rng(11);
  for (int i = 0; i < 1200; ++i) {
    if (i % 25 == 0) {
      // Rotate the torus: a new origin puts the physical wrap anywhere.
      g.scroll_to(int16_t(int(rng() % 200) - 100), int16_t(int(rng() % 200) - 100), no_sink, nullptr);
    }
    const int x0 = g.origin_x() + int(rng() % W), y0 = g.origin_y() + int(rng() % H);
    const int len = int(rng() % 90);
    const int x1 = x0 + int(rng() % unsigned(2 * len + 1)) - len, y1 = y0 + int(rng() % unsigned(2 * len + 1)) - len;
    check_ray(g, rng, x0, y0, x1, y1, (i & 1) ? hm::RayEnd::Hit : hm::RayEnd::Free);
    if (HasFatalFailure()) return;
  }
}

TEST(SonarRay, RejectsBadArguments) {
  TestGrid grid(0, 0);
  hm::GridView& g = grid.view();
  uint16_t n = 5;
  EXPECT_EQ(hm::ray_update(g, 0, 0, 300, 0, hm::RayEnd::Hit, &n), hm::Status::Invalid);
  EXPECT_EQ(n, 0);
  EXPECT_EQ(hm::ray_update(g, -1, 0, 5, 0, hm::RayEnd::Hit, &n), hm::Status::OutOfWindow);
  EXPECT_EQ(g.hash(), TestGrid(0, 0).view().hash()) << "nothing written";
}

TEST(SonarRay, ReciprocalCellConversionIsExact) {
  for (uint32_t u = 0; u <= hm::kRayRelMaxMm; ++u)
    ASSERT_EQ(hm::cell_of_rel_mm(uint16_t(u)), u / hm::kGridCellMm) << u;
  EXPECT_EQ(hm::cell_of_mm(-1), -1);
  EXPECT_EQ(hm::cell_of_mm(-int32_t(hm::kGridCellMm)), -1);
  EXPECT_EQ(hm::cell_of_mm(-int32_t(hm::kGridCellMm) - 1), -2);
  EXPECT_EQ(hm::cell_of_mm(int32_t(hm::kGridCellMm) - 1), 0);
}

struct Scene {
  hm::Grid<96, 96> grid{-48, -48};
  hm::SonarStats stats{};
};

// Cells of the window with a positive count / observed.
void summarize(const hm::GridView& g, std::vector<Cell>& hits, int& observed) {
  observed = 0;
  for (int y = g.origin_y(); y < g.origin_y() + g.height(); ++y)
    for (int x = g.origin_x(); x < g.origin_x() + g.width(); ++x) {
      const uint8_t c = g.code_at(int16_t(x), int16_t(y));
      if (c != hm::kCodeUnknown) ++observed;
      if (c > hm::kCodeFree) hits.push_back({x, y});
    }
}

TEST(SonarUpdate, GeometryMatchesDoublePrecision) {
  std::mt19937 rng(5);
  for (int i = 0; i < 400; ++i) {
    Scene s;
    const hm::PoseMm pose{int32_t(rng() % 1000) - 500, int32_t(rng() % 1000) - 500, hm::bam16_t(rng())};
    const hm::SonarMount m = hm::make_sonar_mount(int16_t(int(rng() % 300) - 150), int16_t(int(rng() % 300) - 150),
                                                  hm::bam16_t(rng()));
    const uint16_t range = uint16_t(200 + rng() % 1500);  // stays inside the 96-cell window
    ASSERT_EQ(hm::sonar_update(s.grid.view(), hm::make_pose_frame(pose), m, hm::RangeSample{range, hm::Status::Ok},
                               hm::kDefaultSonarModel, s.stats),
              hm::Status::Ok);
    const double h = pose.heading_bam * 2 * M_PI / 65536, a = h + m.angle_bam * 2 * M_PI / 65536;
    const double sx = pose.x_mm + m.x_mm * std::cos(h) - m.y_mm * std::sin(h);
    const double sy = pose.y_mm + m.x_mm * std::sin(h) + m.y_mm * std::cos(h);
    const double ex = sx + range * std::cos(a), ey = sy + range * std::sin(a);
    const int cell = hm::kGridCellMm;
    std::vector<Cell> hits;
    int observed = 0;
    summarize(s.grid.view(), hits, observed);
    ASSERT_EQ(hits.size(), 1u) << "exactly one cell incremented";
    EXPECT_LE(std::abs(hits[0].first - int(std::floor(ex / cell))), 1);
    EXPECT_LE(std::abs(hits[0].second - int(std::floor(ey / cell))), 1)
        << "pose " << pose.x_mm << "," << pose.y_mm << "," << pose.heading_bam << " mount " << m.x_mm << "," << m.y_mm
        << "," << m.angle_bam << " range " << range << " hit " << hits[0].first << "," << hits[0].second << " ex " << ex
        << " ey " << ey;
    const int sxc = int(std::floor(sx / cell)), syc = int(std::floor(sy / cell));
    const int cheb = std::max(std::abs(hits[0].first - sxc), std::abs(hits[0].second - syc));
    EXPECT_LE(std::abs(observed - (cheb + 1)), 1) << "one cell per major step";
    EXPECT_EQ(s.stats.hits, 1);
    EXPECT_EQ(uint32_t(observed), s.stats.cells);
  }
}

TEST(SonarUpdate, RejectsInvalidReadingsWithoutWriting) {
  Scene s;
  hm::GridView& g = s.grid.view();
  const hm::PoseFrame f = hm::make_pose_frame(hm::PoseMm{0, 0, 0});
  const hm::SonarMount m = hm::make_sonar_mount(0, 0, 0);
  const uint32_t empty = g.hash();
  const hm::SonarModel& model = hm::kDefaultSonarModel;
  EXPECT_EQ(hm::sonar_update(g, f, m, {uint16_t(model.min_range_mm - 1), hm::Status::Ok}, model, s.stats),
            hm::Status::BelowMinRange);
  EXPECT_EQ(hm::sonar_update(g, f, m, {uint16_t(model.max_range_mm + 1), hm::Status::Ok}, model, s.stats),
            hm::Status::AboveMaxRange);
  EXPECT_EQ(hm::sonar_update(g, f, m, {1000, hm::Status::Invalid}, model, s.stats), hm::Status::Invalid);
  EXPECT_EQ(hm::sonar_update(g, f, m, {1000, hm::Status::BadCrc}, model, s.stats), hm::Status::Invalid);
  const hm::PoseFrame far = hm::make_pose_frame(hm::PoseMm{100000, 0, 0});
  EXPECT_EQ(hm::sonar_update(g, far, m, {1000, hm::Status::Ok}, model, s.stats), hm::Status::OutOfWindow);
  hm::SonarModel bad = model;
  bad.cone_rays = 0;
  EXPECT_EQ(hm::sonar_update(g, f, m, {1000, hm::Status::Ok}, bad, s.stats), hm::Status::Invalid);
  EXPECT_EQ(g.hash(), empty);
  EXPECT_EQ(s.stats.below_min, 1);
  EXPECT_EQ(s.stats.above_max, 1);
  EXPECT_EQ(s.stats.invalid, 3);
  EXPECT_EQ(s.stats.out_of_window, 1);
  EXPECT_EQ(s.stats.hits, 0);
  EXPECT_EQ(s.stats.cells, 0u);
  // Exactly at the limits: accepted.
  EXPECT_EQ(hm::sonar_update(g, f, m, {model.min_range_mm, hm::Status::Ok}, model, s.stats), hm::Status::Ok);
  EXPECT_EQ(hm::sonar_update(g, f, m, {model.max_range_mm, hm::Status::Ok}, model, s.stats), hm::Status::Ok);
}

TEST(SonarUpdate, NoEchoClearsOnlyUpToTheFreeRange) {
  Scene s;
  hm::GridView& g = s.grid.view();
  const hm::PoseFrame f = hm::make_pose_frame(hm::PoseMm{25, 25, 0});
  const hm::SonarMount m = hm::make_sonar_mount(0, 0, 0);
  EXPECT_EQ(hm::sonar_update(g, f, m, {0, hm::Status::NoEcho}, hm::kDefaultSonarModel, s.stats), hm::Status::Ok);
  std::vector<Cell> hits;
  int observed = 0;
  summarize(g, hits, observed);
  EXPECT_TRUE(hits.empty()) << "no-echo never increments";
  EXPECT_EQ(observed, (25 + hm::kHimmFreeRangeMm) / hm::kGridCellMm + 1);
  EXPECT_EQ(g.code_at(int16_t((25 + hm::kHimmFreeRangeMm) / hm::kGridCellMm), 0), hm::kCodeFree);
  EXPECT_EQ(g.code_at(int16_t((25 + hm::kHimmFreeRangeMm) / hm::kGridCellMm + 1), 0), hm::kCodeUnknown);
  EXPECT_EQ(s.stats.no_echo, 1);
  hm::SonarModel none = hm::kDefaultSonarModel;
  none.free_range_mm = 0;
  const uint32_t h = g.hash();
  hm::sonar_update(g, hm::make_pose_frame(hm::PoseMm{25, 1025, 0}), m, {0, hm::Status::NoEcho}, none, s.stats);
  EXPECT_NE(g.hash(), h) << "free range 0 still marks the sensor's own cell free";
}

TEST(SonarUpdate, ConeRaysSpreadAcrossTheBeam) {
  Scene s;
  hm::SonarModel cone = hm::kDefaultSonarModel;
  cone.cone_rays = 3;
  cone.cone_step_bam = hm::bam_from_deg(15);
  ASSERT_EQ(hm::sonar_update(s.grid.view(), hm::make_pose_frame(hm::PoseMm{25, 25, 0}), hm::make_sonar_mount(0, 0, 0),
                             {2000, hm::Status::Ok}, cone, s.stats),
            hm::Status::Ok);
  std::vector<Cell> hits;
  int observed = 0;
  summarize(s.grid.view(), hits, observed);
  ASSERT_EQ(hits.size(), 3u);
  for (const auto& c : hits) {
    const double ang = std::atan2(c.second + 0.5, c.first + 0.5) * 180 / M_PI;
    EXPECT_TRUE(std::abs(ang) < 2 || std::abs(std::abs(ang) - 15) < 2) << ang;
  }
}

}  // namespace
