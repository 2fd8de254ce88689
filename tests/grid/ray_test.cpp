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

hm::Status no_sink(void*, const hm::EvictedStrip&) {
  return hm::Status::Ok;
}

// Fills the window with random codes and returns them. A cell is confidently occupied (at or
// above the clearing stop) with probability stops_per_256 / 256, else it holds a code below it.
std::map<Cell, uint8_t> randomize(hm::GridView& g, std::mt19937& rng, unsigned stops_per_256) {
  std::map<Cell, uint8_t> m;
  const unsigned below = hm::kCodeClearStop < 16 ? hm::kCodeClearStop : 16;
  for (int y = g.origin_y(); y < g.origin_y() + H; ++y)
    for (int x = g.origin_x(); x < g.origin_x() + W; ++x) {
      const bool stop = below < 16 && rng() % 256 < stops_per_256;
      const uint8_t c = uint8_t(stop ? below + rng() % (16 - below) : rng() % below);
      g.set_code(int16_t(x), int16_t(y), c);
      m[{x, y}] = c;
    }
  return m;
}

// The ray against the reference: line cells decremented in order up to the first one at or above
// the clearing stop, which a Hit ray decrements too and a Free ray leaves alone, and nothing
// behind it; the end cell of a Hit ray that got there (not clipped, not stopped) incremented.
void check_ray(hm::GridView& g, std::mt19937& rng, int x0, int y0, int x1, int y1, hm::RayEnd end,
               unsigned stops_per_256 = 8) {
  auto before = randomize(g, rng, stops_per_256);
  uint16_t cells = 0;
  ASSERT_EQ(hm::ray_update(g, int16_t(x0), int16_t(y0), int16_t(x1), int16_t(y1), end, &cells),
            hm::Status::Ok);
  const auto line = reference_line(x0, y0, x1, y1, g.origin_x(), g.origin_y());
  const bool reached = !line.empty() && line.back() == Cell{x1, y1};
  auto expect = before;
  size_t written = 0;
  for (size_t i = 0; i < line.size(); ++i) {
    const bool hit = end == hm::RayEnd::Hit && reached && i + 1 == line.size();
    uint8_t& c = expect[line[i]];
    const bool stop = !hit && hm::himm_stops_clear(c);
    if (stop && end == hm::RayEnd::Free) break;
    c = hit ? hm::himm_inc(c) : hm::himm_dec(c);
    ++written;
    if (stop) break;
  }
  EXPECT_EQ(cells, written) << x0 << "," << y0 << " -> " << x1 << "," << y1;
  for (const auto& [cell, code] : expect) {
    ASSERT_EQ(g.code_at(int16_t(cell.first), int16_t(cell.second)), code)
        << "cell " << cell.first << "," << cell.second << " ray " << x0 << "," << y0 << " -> " << x1
        << "," << y1 << " origin " << g.origin_x() << "," << g.origin_y();
  }
}

TEST(SonarRay, ExactCellsInAllOctants) {
  TestGrid grid(0, 0);
  hm::GridView& g = grid.view();
  std::mt19937 rng(3);
  // Octant representatives (including the axes and diagonals), from the window centre.
  const int cx = 20, cy = 15;
  const std::vector<Cell> ends = {{9, 3},  {3, 9},  {-3, 9},  {-9, 3}, {-9, -3}, {-3, -9},
                                  {3, -9}, {9, -3}, {9, 0},   {0, 9},  {-9, 0},  {0, -9},
                                  {7, 7},  {-7, 7}, {-7, -7}, {7, -7}, {12, 1},  {1, -12},
                                  {0, 0},  {1, 0},  {2, 1},   {-1, 2}};
  for (const auto& e : ends)
    for (auto end : {hm::RayEnd::Hit, hm::RayEnd::Free})
      check_ray(g, rng, cx, cy, cx + e.first, cy + e.second, end);
}

TEST(SonarRay, RandomRaysAcrossTorusWrapsAndClipping) {
  TestGrid grid(0, 0);
  hm::GridView& g = grid.view();
  std::mt19937 rng(11);
  for (int i = 0; i < 1200; ++i) {
    if (i % 25 == 0) {
      // Rotate the torus: a new origin puts the physical wrap anywhere.
      g.scroll_to(int16_t(int(rng() % 200) - 100), int16_t(int(rng() % 200) - 100), no_sink,
                  nullptr);
    }
    const int x0 = g.origin_x() + int(rng() % W), y0 = g.origin_y() + int(rng() % H);
    const int len = int(rng() % 90);
    const int x1 = x0 + int(rng() % unsigned(2 * len + 1)) - len,
              y1 = y0 + int(rng() % unsigned(2 * len + 1)) - len;
    // Every third ray over a map without confident cells: full-length walks through the wraps.
    check_ray(g, rng, x0, y0, x1, y1, (i & 1) ? hm::RayEnd::Hit : hm::RayEnd::Free,
              i % 3 == 0 ? 0 : 8);
    if (HasFatalFailure()) return;
  }
}

// A line of cells along one of the four walkers' directions with both nibble phases: the ray
// decrements the cells before the first confidently occupied one and nothing behind it (the hit
// cell is not incremented); the stop cell itself loses one count to a Hit ray (an echo from
// farther away) and nothing to a Free ray (no echo); one count below the stop does not stop it.
// Host: the C twin; the AVR assembly gives the same bits in tests/target (stage "rays") and the
// golden grid trace.
TEST(SonarRay, ClearingStopsAtAConfidentlyOccupiedCell) {
  if (hm::kGridClearStop == 0) GTEST_SKIP() << "clearing stop off in this configuration";
  struct Case {
    int dx, dy;  // ray from the window centre, 12 major steps
  };
  const Case cases[] = {{12, 5}, {-12, 5}, {12, -5}, {-12, -5},
                        {5, 12}, {-5, 12}, {5, -12}, {-5, -12}};
  const uint8_t stop = hm::kCodeClearStop;
  const uint8_t weak = uint8_t(stop - 1);
  for (const Case& c : cases) {
    for (int at = 1; at <= 6; ++at) {  // odd and even steps: both nibble phases on x-major rays
      for (auto end : {hm::RayEnd::Hit, hm::RayEnd::Free}) {
        TestGrid grid(0, 0);
        hm::GridView& g = grid.view();
        const int x0 = 20, y0 = 15;
        const auto line = reference_line(x0, y0, x0 + c.dx, y0 + c.dy, 0, 0);
        ASSERT_EQ(line.size(), 13u);
        for (const Cell& k : line)
          g.set_code(int16_t(k.first), int16_t(k.second), hm::code_from_count(2));
        // A weaker cell before the stop cell is passed like any other.
        g.set_code(int16_t(line[size_t(at - 1)].first), int16_t(line[size_t(at - 1)].second), weak);
        g.set_code(int16_t(line[size_t(at)].first), int16_t(line[size_t(at)].second), stop);
        uint16_t cells = 0;
        ASSERT_EQ(hm::ray_update(g, int16_t(x0), int16_t(y0), int16_t(x0 + c.dx),
                                 int16_t(y0 + c.dy), end, &cells),
                  hm::Status::Ok);
        const size_t decremented = end == hm::RayEnd::Hit ? size_t(at) + 1 : size_t(at);
        EXPECT_EQ(cells, decremented) << c.dx << "," << c.dy << " stop at " << at;
        for (size_t i = 0; i < line.size(); ++i) {
          const uint8_t was = i == size_t(at)       ? stop
                              : i + 1 == size_t(at) ? weak
                                                    : hm::code_from_count(2);
          const uint8_t want = i < decremented ? hm::himm_dec(was) : was;
          EXPECT_EQ(g.code_at(int16_t(line[i].first), int16_t(line[i].second)), want)
              << "ray " << c.dx << "," << c.dy << " stop at " << at << " cell " << i;
        }
      }
    }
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
    const hm::PoseMm pose{int32_t(rng() % 1000) - 500, int32_t(rng() % 1000) - 500,
                          hm::bam16_t(rng())};
    const hm::SonarMount m = hm::make_sonar_mount(
        int16_t(int(rng() % 300) - 150), int16_t(int(rng() % 300) - 150), hm::bam16_t(rng()));
    const uint16_t range = uint16_t(200 + rng() % 1500);  // stays inside the 96-cell window
    ASSERT_EQ(
        hm::sonar_update(s.grid.view(), hm::make_pose_frame(pose), m,
                         hm::RangeSample{range, hm::Status::Ok}, hm::kDefaultSonarModel, s.stats),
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
        << "pose " << pose.x_mm << "," << pose.y_mm << "," << pose.heading_bam << " mount "
        << m.x_mm << "," << m.y_mm << "," << m.angle_bam << " range " << range << " hit "
        << hits[0].first << "," << hits[0].second << " ex " << ex << " ey " << ey;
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
  EXPECT_EQ(
      hm::sonar_update(g, f, m, {uint16_t(model.min_range_mm - 1), hm::Status::Ok}, model, s.stats),
      hm::Status::BelowMinRange);
  EXPECT_EQ(
      hm::sonar_update(g, f, m, {uint16_t(model.max_range_mm + 1), hm::Status::Ok}, model, s.stats),
      hm::Status::AboveMaxRange);
  EXPECT_EQ(hm::sonar_update(g, f, m, {1000, hm::Status::Invalid}, model, s.stats),
            hm::Status::Invalid);
  EXPECT_EQ(hm::sonar_update(g, f, m, {1000, hm::Status::BadCrc}, model, s.stats),
            hm::Status::Invalid);
  const hm::PoseFrame far = hm::make_pose_frame(hm::PoseMm{100000, 0, 0});
  EXPECT_EQ(hm::sonar_update(g, far, m, {1000, hm::Status::Ok}, model, s.stats),
            hm::Status::OutOfWindow);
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
  EXPECT_EQ(hm::sonar_update(g, f, m, {model.min_range_mm, hm::Status::Ok}, model, s.stats),
            hm::Status::Ok);
  EXPECT_EQ(hm::sonar_update(g, f, m, {model.max_range_mm, hm::Status::Ok}, model, s.stats),
            hm::Status::Ok);
}

TEST(SonarUpdate, NoEchoClearsOnlyUpToTheFreeRange) {
  Scene s;
  hm::GridView& g = s.grid.view();
  const hm::PoseFrame f = hm::make_pose_frame(hm::PoseMm{25, 25, 0});
  const hm::SonarMount m = hm::make_sonar_mount(0, 0, 0);
  EXPECT_EQ(hm::sonar_update(g, f, m, {0, hm::Status::NoEcho}, hm::kDefaultSonarModel, s.stats),
            hm::Status::Ok);
  std::vector<Cell> hits;
  int observed = 0;
  summarize(g, hits, observed);
  EXPECT_TRUE(hits.empty()) << "no-echo never increments";
  EXPECT_EQ(observed, (25 + hm::kHimmFreeRangeMm) / hm::kGridCellMm + 1);
  EXPECT_EQ(g.code_at(int16_t((25 + hm::kHimmFreeRangeMm) / hm::kGridCellMm), 0), hm::kCodeFree);
  EXPECT_EQ(g.code_at(int16_t((25 + hm::kHimmFreeRangeMm) / hm::kGridCellMm + 1), 0),
            hm::kCodeUnknown);
  EXPECT_EQ(s.stats.no_echo, 1);
  hm::SonarModel none = hm::kDefaultSonarModel;
  none.free_range_mm = 0;
  const uint32_t h = g.hash();
  hm::sonar_update(g, hm::make_pose_frame(hm::PoseMm{25, 1025, 0}), m, {0, hm::Status::NoEcho},
                   none, s.stats);
  EXPECT_NE(g.hash(), h) << "free range 0 still marks the sensor's own cell free";
}

// A no-echo reading clears up to the free range, but not a confidently occupied cell: the wall
// cell keeps its count and what lies behind it stays unobserved.
TEST(SonarUpdate, NoEchoClearingStopsAtAConfidentlyOccupiedCell) {
  if (hm::kGridClearStop == 0) GTEST_SKIP() << "clearing stop off in this configuration";
  for (uint8_t count : {uint8_t(hm::kGridClearStop - 1), hm::kGridClearStop, hm::kGridCeiling}) {
    Scene s;
    hm::GridView& g = s.grid.view();
    const int16_t wall_x = 10;  // 525 mm from the sensor at x = 25 mm, well inside the free range
    g.set_code(wall_x, 0, hm::code_from_count(count));
    const hm::PoseFrame f = hm::make_pose_frame(hm::PoseMm{25, 25, 0});
    ASSERT_EQ(hm::sonar_update(g, f, hm::make_sonar_mount(0, 0, 0), {0, hm::Status::NoEcho},
                               hm::kDefaultSonarModel, s.stats),
              hm::Status::Ok);
    const bool stops = count >= hm::kGridClearStop;
    for (int16_t x = 0; x < wall_x; ++x)
      EXPECT_EQ(g.code_at(x, 0), hm::kCodeFree) << "cleared before the wall";
    EXPECT_EQ(g.code_at(wall_x, 0),
              stops ? hm::code_from_count(count) : hm::himm_dec(hm::code_from_count(count)))
        << int(count);
    const int16_t last = int16_t((25 + hm::kHimmFreeRangeMm) / hm::kGridCellMm);
    EXPECT_EQ(g.code_at(int16_t(wall_x + 1), 0), stops ? hm::kCodeUnknown : hm::kCodeFree)
        << int(count);
    EXPECT_EQ(g.code_at(last, 0), stops ? hm::kCodeUnknown : hm::kCodeFree) << int(count);
    EXPECT_EQ(s.stats.cells, stops ? uint32_t(wall_x) : uint32_t(last + 1)) << int(count);
  }
}

// An echo from behind a confidently occupied cell (a beam passing a known wall to a farther echo):
// the cells before it are decremented, the wall cell loses one count and still blocks, the cells
// behind it and the echo's cell are left alone.
TEST(SonarUpdate, EchoBehindAConfidentlyOccupiedCellIsNotMarked) {
  if (hm::kGridClearStop == 0) GTEST_SKIP() << "clearing stop off in this configuration";
  Scene s;
  hm::GridView& g = s.grid.view();
  g.set_code(10, 0, hm::code_from_count(hm::kGridClearStop));
  ASSERT_EQ(
      hm::sonar_update(g, hm::make_pose_frame(hm::PoseMm{25, 25, 0}), hm::make_sonar_mount(0, 0, 0),
                       {1000, hm::Status::Ok}, hm::kDefaultSonarModel, s.stats),
      hm::Status::Ok);
  for (int16_t x = 0; x < 10; ++x)
    EXPECT_EQ(g.code_at(x, 0), hm::kCodeFree) << "cleared before the wall";
  EXPECT_EQ(g.code_at(10, 0), hm::code_from_count(uint8_t(hm::kGridClearStop - 1)))
      << "one count off the wall";
  EXPECT_EQ(g.code_at(11, 0), hm::kCodeUnknown);
  EXPECT_EQ(g.code_at(20, 0), hm::kCodeUnknown) << "the echo's cell (1025 mm) is behind the stop";
  EXPECT_EQ(s.stats.hits, 1);
  EXPECT_EQ(s.stats.cells, 11u);
}

TEST(SonarUpdate, ConeRaysSpreadAcrossTheBeam) {
  Scene s;
  hm::SonarModel cone = hm::kDefaultSonarModel;
  cone.cone_rays = 3;
  cone.cone_step_bam = hm::bam_from_deg(15);
  ASSERT_EQ(hm::sonar_update(s.grid.view(), hm::make_pose_frame(hm::PoseMm{25, 25, 0}),
                             hm::make_sonar_mount(0, 0, 0), {2000, hm::Status::Ok}, cone, s.stats),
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
