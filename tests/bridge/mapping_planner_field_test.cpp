// Exploration building blocks: the clearance field against brute force, the bucket-queue Dijkstra
// against a reference on random grids, the escape corridor, the sight test (leaks, gaps, walls)
// and the progress watch.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "hm/bridge/mapping/explore_watch.hpp"
#include "hm/bridge/mapping/planner_field.hpp"
#include "hm/bridge/mapping/sight.hpp"

namespace hm::mapping {
namespace {

constexpr uint8_t kF = static_cast<uint8_t>(CellClass::Free);
constexpr uint8_t kO = static_cast<uint8_t>(CellClass::Occupied);
constexpr uint8_t kU = static_cast<uint8_t>(CellClass::Unknown);

// A class grid from rows of text, top row first: '.' free, '#' occupied, ' ' unknown.
struct TextGrid {
  std::vector<uint8_t> cells;
  ClassGridView view;
  explicit TextGrid(const std::vector<const char*>& rows) {
    const int32_t h = int32_t(rows.size());
    const int32_t w = int32_t(std::char_traits<char>::length(rows[0]));
    cells.assign(size_t(w * h), kU);
    for (int32_t r = 0; r < h; ++r) {
      for (int32_t x = 0; x < w; ++x) {
        const char c = rows[size_t(r)][x];
        cells[size_t((h - 1 - r) * w + x)] = c == '.' ? kF : c == '#' ? kO : kU;
      }
    }
    view = ClassGridView{cells.data(), w, h, 0, 0};
  }
};

TEST(ClearanceField, WithinChamferErrorOfEuclidean) {
  std::mt19937 rng(7);
  std::vector<uint8_t> cells(40 * 30, kF);
  for (auto& c : cells) c = (rng() % 50 == 0) ? kO : kF;
  const ClassGridView v{cells.data(), 40, 30, 0, 0};
  std::vector<uint8_t> clear;
  clearance_field(v, clear);
  for (int32_t y = 0; y < 30; ++y) {
    for (int32_t x = 0; x < 40; ++x) {
      double best = 1e9;
      for (int32_t j = 0; j < 30; ++j) {
        for (int32_t i = 0; i < 40; ++i) {
          if (cells[size_t(j * 40 + i)] == kO) best = std::min(best, std::hypot(i - x, j - y));
        }
      }
      const double got = clear[size_t(y * 40 + x)] / double(kStepCost);
      if (best * kStepCost >= 255.0) continue;              // saturated
      EXPECT_GE(got, best * 0.98) << x << "," << y;         // 14 for a diagonal: 1 % under
      EXPECT_LE(got, best * 1.09 + 1e-9) << x << "," << y;  // at most 8 % over
    }
  }
}

// The chamfer passes as the plain per-cell recurrence (the neighbour terms cell by cell, in scan
// order), for the byte-for-byte check of the blocked implementation.
std::vector<uint8_t> chamfer_reference(const std::vector<uint8_t>& cells, int32_t w, int32_t h) {
  std::vector<uint8_t> d(cells.size(), 255);
  for (size_t i = 0; i < cells.size(); ++i) d[i] = cells[i] == kO ? 0 : 255;
  auto at = [&](int32_t x, int32_t y) -> uint8_t& { return d[size_t(y * w + x)]; };
  auto sat = [](uint8_t a, uint32_t b) { return uint8_t(std::min<uint32_t>(255u, a + b)); };
  for (int32_t y = 0; y < h; ++y) {
    for (int32_t x = 0; x < w; ++x) {
      uint8_t v = at(x, y);
      if (x > 0) v = std::min(v, sat(at(x - 1, y), kStepCost));
      if (y > 0) {
        v = std::min(v, sat(at(x, y - 1), kStepCost));
        if (x > 0) v = std::min(v, sat(at(x - 1, y - 1), kDiagCost));
        if (x + 1 < w) v = std::min(v, sat(at(x + 1, y - 1), kDiagCost));
      }
      at(x, y) = v;
    }
  }
  for (int32_t y = h - 1; y >= 0; --y) {
    for (int32_t x = w - 1; x >= 0; --x) {
      uint8_t v = at(x, y);
      if (x + 1 < w) v = std::min(v, sat(at(x + 1, y), kStepCost));
      if (y + 1 < h) {
        v = std::min(v, sat(at(x, y + 1), kStepCost));
        if (x > 0) v = std::min(v, sat(at(x - 1, y + 1), kDiagCost));
        if (x + 1 < w) v = std::min(v, sat(at(x + 1, y + 1), kDiagCost));
      }
      at(x, y) = v;
    }
  }
  return d;
}

TEST(ClearanceField, EqualsThePerCellRecurrenceToTheByte) {
  std::mt19937 rng(5);
  // Widths around the 16-cell blocks (0, 1, 2 interior cells, one block, a block and a rest, many
  // blocks) and obstacle densities from one cell to a crowd; far rows and columns saturate.
  for (int32_t w : {1, 2, 3, 17, 18, 19, 33, 70, 130}) {
    for (int32_t h : {1, 2, 9, 64}) {
      for (uint32_t per : {2u, 30u, 400u}) {
        std::vector<uint8_t> cells(size_t(w * h), kF);
        for (auto& c : cells) c = rng() % per == 0 ? kO : kF;
        cells[size_t(rng() % cells.size())] = kO;
        std::vector<uint8_t> got;
        clearance_field(ClassGridView{cells.data(), w, h, 0, 0}, got);
        // The implementation passes over the obstacles' bounding box grown by 255 units; cells
        // beyond it are 255 in both.
        EXPECT_EQ(got, chamfer_reference(cells, w, h)) << w << " x " << h << ", 1 in " << per;
      }
    }
  }
}

// Reference: array Dijkstra with the same integer costs and move rules.
std::vector<uint32_t> reference(const CostGrid& g, Cell start) {
  const PlannerGrid& p = g.grid;
  const int32_t w = p.width;
  const size_t n = p.blocked.size();
  std::vector<uint32_t> d(n, kUnreached);
  std::vector<bool> done(n, false);
  const int32_t s = start.y * w + start.x;
  auto ok = [&](int32_t x, int32_t y) {
    return x >= 0 && y >= 0 && x < w && y < p.height &&
           (y * w + x == s || p.blocked[size_t(y * w + x)] == 0);
  };
  d[size_t(s)] = 0;
  for (;;) {
    int32_t b = -1;
    for (int32_t i = 0; i < int32_t(n); ++i) {
      if (!done[size_t(i)] && d[size_t(i)] != kUnreached && (b < 0 || d[size_t(i)] < d[size_t(b)]))
        b = i;
    }
    if (b < 0) break;
    done[size_t(b)] = true;
    const int32_t x = b % w;
    const int32_t y = b / w;
    for (int32_t dy = -1; dy <= 1; ++dy) {
      for (int32_t dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !ok(x + dx, y + dy)) continue;
        if (dx != 0 && dy != 0 && (!ok(x + dx, y) || !ok(x, y + dy))) continue;
        const size_t ni = size_t((y + dy) * w + x + dx);
        const uint32_t c =
            d[size_t(b)] + (dx != 0 && dy != 0 ? kDiagCost : kStepCost) + g.penalty[ni];
        if (c < d[ni]) d[ni] = c;
      }
    }
  }
  return d;
}

TEST(DistanceField, MatchesReferenceOnRandomGridsAndHandsOutCellsInOrder) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    CostGrid g;
    g.grid.width = 17;
    g.grid.height = 13;
    g.grid.blocked.resize(17 * 13);
    g.penalty.resize(17 * 13);
    for (size_t i = 0; i < g.penalty.size(); ++i) {
      g.grid.blocked[i] = rng() % 4 == 0 ? 1 : 0;
      g.penalty[i] = static_cast<uint8_t>(rng() % 3 == 0 ? rng() % 40 : 0);
    }
    const Cell start{int32_t(rng() % 17), int32_t(rng() % 13)};
    const std::vector<uint32_t> want = reference(g, start);
    DistanceField f;
    f.reset(g, start);
    int64_t i = 0;
    uint32_t c = 0;
    uint32_t last = 0;
    while (f.next(i, c)) {
      EXPECT_GE(c, last);
      last = c;
      EXPECT_EQ(c, want[size_t(i)]);
      // The path back to the start costs what the field says.
      const std::vector<Cell> path = f.path_to(i);
      ASSERT_FALSE(path.empty());
      EXPECT_EQ(path.front(), start);
      uint32_t sum = 0;
      for (size_t k = 1; k < path.size(); ++k) {
        const bool diag = path[k].x != path[k - 1].x && path[k].y != path[k - 1].y;
        sum += (diag ? kDiagCost : kStepCost) + g.penalty[size_t(path[k].y * 17 + path[k].x)];
      }
      EXPECT_EQ(sum, c);
    }
    for (size_t k = 0; k < want.size(); ++k) {
      EXPECT_EQ(f.cost(int64_t(k)), want[k]) << "trial " << trial << " cell " << k;
    }
  }
}

TEST(CostGrid, DoorOfSixtyCentimetresStaysOpenForTheRobot) {
  // A wall with a 12-cell (0.6 m at 5 cm) door; radius 0.10 m + half a cell = 2.5 cells.
  std::vector<uint8_t> cells(30 * 11, kF);
  for (int32_t x = 0; x < 30; ++x) {
    if (x < 9 || x >= 21) cells[size_t(5 * 30 + x)] = kO;
  }
  const ClassGridView v{cells.data(), 30, 11, 0, 0};
  std::vector<uint8_t> clear;
  clearance_field(v, clear);
  CostGrid g;
  make_cost_grid(v, clear, CostParams{}, g);
  int32_t open = 0;
  for (int32_t x = 0; x < 30; ++x) open += g.grid.blocked[size_t(5 * 30 + x)] == 0 ? 1 : 0;
  EXPECT_EQ(open, 8);  // cells 11..18: 3 cells from each jamb centre
  DistanceField f;
  f.reset(g, Cell{15, 0});
  f.finish();
  EXPECT_NE(f.cost(10 * 30 + 15), kUnreached);
  // The penalty band makes the door's middle cheaper than its edge.
  EXPECT_LT(g.penalty[size_t(5 * 30 + 15)], g.penalty[size_t(5 * 30 + 11)]);
}

TEST(CarveEscape, RobotInsideTheBlockedBandGetsOut) {
  const TextGrid t({"..........", "..........", "..........", "##########"});
  std::vector<uint8_t> clear;
  clearance_field(t.view, clear);
  CostParams p;
  p.blocked_radius_cells = 2.5;
  CostGrid g;
  make_cost_grid(t.view, clear, p, g);
  const Cell start{5, 1};  // one cell above the wall: blocked, and so are its neighbours
  ASSERT_FALSE(g.grid.free(Cell{5, 2}));
  DistanceField before;
  before.reset(g, start);
  before.finish();
  EXPECT_EQ(before.cost(3 * 10 + 5), kUnreached);
  EXPECT_TRUE(carve_escape(t.view, start, 8, g));
  DistanceField after;
  after.reset(g, start);
  after.finish();
  EXPECT_NE(after.cost(3 * 10 + 5), kUnreached);
}

struct SightCase {
  const char* name;
  std::vector<const char*> rows;
  Cell probe;
  Sight want;
};

class SightTest : public ::testing::TestWithParam<SightCase> {};

TEST_P(SightTest, ClassifiesCell) {
  const SightCase& c = GetParam();
  const TextGrid t(c.rows);
  SightGrid s;
  s.reset(t.view, 4.0, 2);  // 0.2 m at 5 cm
  EXPECT_EQ(s.at(c.probe.x, c.probe.y), c.want) << c.name;
}

INSTANTIATE_TEST_SUITE_P(
    Mapping, SightTest,
    ::testing::Values(
        SightCase{"one-cell leak in a wall", {"....", "#.##", "...."}, {1, 1}, Sight::Blocked},
        SightCase{"three-cell gap", {".....", "#...#", "....."}, {2, 1}, Sight::Blocked},
        SightCase{"four-cell gap", {"......", "#....#", "......"}, {1, 1}, Sight::Clear},
        SightCase{"floor along a wall", {"#####", ".....", "....."}, {2, 1}, Sight::Clear},
        SightCase{"leak in a diagonal wall",
                  {"....#", "...#.", ".....", ".#...", "#...."},
                  {2, 2},
                  Sight::Blocked},
        SightCase{"beside a diagonal wall",
                  {"....#", "...#.", "..#..", ".#...", "#...."},
                  {3, 1},
                  Sight::Clear},
        SightCase{"unknown speckle", {"...", ". .", "..."}, {1, 1}, Sight::Unknown},
        SightCase{"occupied", {"...", ".#.", "..."}, {1, 1}, Sight::Blocked}),
    [](const ::testing::TestParamInfo<SightCase>& i) {
      std::string n = i.param.name;
      for (char& ch : n) ch = std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
      return n;
    });

TEST(MarkLooked, RecordsDistanceThroughFreeAndShortUnknownNotThroughWalls) {
  const TextGrid t({"..........", "..........", "##########", "..........", "R........."});
  SightGrid s;
  s.reset(t.view, 4.0, 2);
  CellLayer<uint8_t> looked(255);
  looked.align(t.view);
  SonarRing all;
  all.count = 0;  // every direction
  mark_looked(s, RayFan(8, 64), Cell{0, 0}, 0.0, all, 2, looked);
  EXPECT_EQ(looked.get(Cell{5, 0}), 5);
  EXPECT_EQ(looked.get(Cell{0, 1}), 1);
  EXPECT_EQ(looked.get(Cell{3, 3}), 255);  // behind the wall
}

struct WatchStep {
  int64_t known;
  int64_t goal;
  double path;
  double dist;
  int32_t idle;  // expected
};

TEST(ProgressWatch, CountsPlansWithoutGainOrApproach) {
  // Gain threshold 10 cells.
  const std::vector<WatchStep> steps = {
      {100, 1, 20.0, 20.0, 0},  // first plan: progress
      {105, 1, 19.5, 19.8, 1},  // less than a cell closer, 5 cells gained: nothing
      {108, 1, 18.9, 19.5, 0},  // a cell closer by path: progress
      {108, 2, 30.0, 30.0, 1},  // a new goal alone is no progress
      {108, 1, 18.9, 19.5, 2},  // back to goal 1, not closer than its best
      {108, 2, 30.0, 30.0, 3},  // swinging A-B-A-B: still nothing
      {108, 2, 30.0, 28.9, 0},  // straight-line a cell closer: progress
      {117, 3, 5.0, 5.0, 1},    // 9 new cells since the last progress (108): nothing
      {118, 3, 5.0, 5.0, 0},    // 10: progress
  };
  ProgressWatch w(10);
  for (size_t i = 0; i < steps.size(); ++i) {
    const WatchStep& s = steps[i];
    EXPECT_EQ(w.update(s.known, s.goal, s.path, s.dist), s.idle) << "step " << i;
  }
}

TEST(Recovery, SweepKeepsItsTargetHeadingAndEnds) {
  Recovery r;
  r.start_sweep(Pose2{1.0, 2.0, 0.0}, 2.0, 3);
  RecoveryCommand c;
  ASSERT_TRUE(r.step(Pose2{1.0, 2.0, 0.5}, 0.1, 0.3, c));
  EXPECT_TRUE(c.has_heading);
  EXPECT_NEAR(c.heading_rad, 2.0, 1e-12);  // fixed at the start, not 0.5 + 2
  EXPECT_NEAR(c.waypoint.x_m, 1.0, 1e-12);
  EXPECT_FALSE(r.step(Pose2{1.0, 2.0, 1.9}, 0.1, 0.3, c));  // turned: done
  EXPECT_FALSE(r.active());
  r.start_back_off(Point2{0.0, 0.0}, 2);
  EXPECT_TRUE(r.step(Pose2{1.0, 0.0, 0.0}, 0.1, 0.3, c));
  EXPECT_TRUE(r.step(Pose2{1.0, 0.0, 0.0}, 0.1, 0.3, c));
  EXPECT_FALSE(r.step(Pose2{1.0, 0.0, 0.0}, 0.1, 0.3, c));  // out of plans
}

}  // namespace
}  // namespace hm::mapping
