// Planner: A* and Dijkstra against an independent O(V^2) Dijkstra; inflation; simplification.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "hm/bridge/mapping/planner.hpp"

namespace hm::mapping {
namespace {

// Reference shortest distances (array Dijkstra, no heap): 8-connected, diagonal only when both side
// cells are free, the start always free.
std::vector<double> reference(const PlannerGrid& g, Cell start) {
  const int32_t w = g.width;
  const int32_t h = g.height;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> d(size_t(w * h), inf);
  std::vector<bool> done(size_t(w * h), false);
  const int32_t s = (start.y - g.origin_y) * w + (start.x - g.origin_x);
  auto ok = [&](int32_t x, int32_t y) {
    return x >= 0 && y >= 0 && x < w && y < h &&
           (y * w + x == s || g.blocked[size_t(y * w + x)] == 0);
  };
  d[size_t(s)] = 0.0;
  for (;;) {
    int32_t best = -1;
    for (int32_t i = 0; i < w * h; ++i) {
      if (!done[size_t(i)] && d[size_t(i)] < inf && (best < 0 || d[size_t(i)] < d[size_t(best)])) {
        best = i;
      }
    }
    if (best < 0) {
      break;
    }
    done[size_t(best)] = true;
    const int32_t x = best % w;
    const int32_t y = best / w;
    for (int32_t dy = -1; dy <= 1; ++dy) {
      for (int32_t dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !ok(x + dx, y + dy)) {
          continue;
        }
        if (dx != 0 && dy != 0 && (!ok(x + dx, y) || !ok(x, y + dy))) {
          continue;
        }
        const double c = d[size_t(best)] + ((dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0);
        const size_t n = size_t((y + dy) * w + x + dx);
        if (c < d[n]) {
          d[n] = c;
        }
      }
    }
  }
  return d;
}

PlannerGrid random_grid(std::mt19937& rng, int32_t w, int32_t h, double p_block) {
  PlannerGrid g;
  g.width = w;
  g.height = h;
  g.origin_x = -5;
  g.origin_y = 3;
  std::bernoulli_distribution b(p_block);
  g.blocked.resize(size_t(w * h));
  for (auto& c : g.blocked) {
    c = b(rng) ? 1 : 0;
  }
  return g;
}

TEST(Planner, AStarAndDijkstraMatchReferenceOnRandomGrids) {
  for (uint32_t seed = 1; seed <= 40; ++seed) {
    std::mt19937 rng(seed);
    const PlannerGrid g = random_grid(rng, 18 + int32_t(seed % 7), 14 + int32_t(seed % 5), 0.28);
    const Cell start{g.origin_x + int32_t(rng() % uint32_t(g.width)),
                     g.origin_y + int32_t(rng() % uint32_t(g.height))};
    const std::vector<double> ref = reference(g, start);
    const std::vector<double> dj = dijkstra_distances(g, start);
    ASSERT_EQ(ref.size(), dj.size());
    for (size_t i = 0; i < ref.size(); ++i) {
      if (std::isinf(ref[i])) {
        ASSERT_TRUE(std::isinf(dj[i]));
      } else {
        ASSERT_NEAR(dj[i], ref[i], 1e-9);
      }
    }
    for (int k = 0; k < 10; ++k) {
      const Cell goal{g.origin_x + int32_t(rng() % uint32_t(g.width)),
                      g.origin_y + int32_t(rng() % uint32_t(g.height))};
      const size_t gi = size_t((goal.y - g.origin_y) * g.width + goal.x - g.origin_x);
      double cost = -1.0;
      const auto path = plan_astar(g, start, goal, &cost);
      if (std::isinf(ref[gi]) || (goal != start && !g.free(goal))) {
        EXPECT_FALSE(path) << "seed " << seed;
        continue;
      }
      ASSERT_TRUE(path) << "seed " << seed;
      EXPECT_NEAR(cost, ref[gi], 1e-9);
      // The path is valid and its length is the reported cost.
      ASSERT_EQ(path->front(), start);
      ASSERT_EQ(path->back(), goal);
      double len = 0.0;
      for (size_t i = 1; i < path->size(); ++i) {
        const Cell a = (*path)[i - 1];
        const Cell b = (*path)[i];
        const int32_t dx = b.x - a.x;
        const int32_t dy = b.y - a.y;
        ASSERT_LE(std::abs(dx), 1);
        ASSERT_LE(std::abs(dy), 1);
        ASSERT_TRUE(g.free(b));
        if (dx != 0 && dy != 0) {
          const bool side1 = g.free(Cell{a.x + dx, a.y}) || Cell{a.x + dx, a.y} == start;
          const bool side2 = g.free(Cell{a.x, a.y + dy}) || Cell{a.x, a.y + dy} == start;
          ASSERT_TRUE(side1 && side2);
        }
        len += (dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0;
      }
      EXPECT_NEAR(len, ref[gi], 1e-9);
    }
  }
}

TEST(Planner, InflationDiskAndUnknown) {
  std::vector<uint8_t> cls(21 * 21, uint8_t(CellClass::Free));
  cls[10 * 21 + 10] = uint8_t(CellClass::Occupied);
  cls[0] = uint8_t(CellClass::Unknown);
  const ClassGridView v{cls.data(), 21, 21, 0, 0};
  const PlannerGrid g = make_inflated_grid(v, 2.5, true);
  for (int32_t y = 0; y < 21; ++y) {
    for (int32_t x = 0; x < 21; ++x) {
      const bool in_disk = (x - 10) * (x - 10) + (y - 10) * (y - 10) <= 6;  // r^2 = 6.25
      const bool expected = in_disk || (x == 0 && y == 0);
      EXPECT_EQ(!g.free(Cell{x, y}), expected) << x << "," << y;
    }
  }
  EXPECT_TRUE(make_inflated_grid(v, 2.5, false).free(Cell{0, 0}));
}

TEST(Planner, InflatedObstaclesRespected) {
  // A wall across the grid at x = 15 with a gap of `gap` cells; radius 2 cells.
  for (int32_t gap : {3, 4, 5, 6}) {
    const int32_t w = 30;
    const int32_t h = 30;
    std::vector<uint8_t> cls(size_t(w * h), uint8_t(CellClass::Free));
    for (int32_t y = 0; y < h; ++y) {
      if (y < 12 || y >= 12 + gap) {
        cls[size_t(y * w + 15)] = uint8_t(CellClass::Occupied);
      }
    }
    const ClassGridView v{cls.data(), w, h, 0, 0};
    const PlannerGrid g = make_inflated_grid(v, 2.0, true);
    const auto path = plan_astar(g, Cell{3, 3}, Cell{27, 25});
    // The robot's centre needs a cell at distance > 2 from both gap edges: gap >= 5.
    EXPECT_EQ(bool(path), gap >= 5) << gap;
    if (path) {
      for (const Cell& c : *path) {
        for (int32_t y = 0; y < h; ++y) {
          for (int32_t x = 0; x < w; ++x) {
            if (cls[size_t(y * w + x)] == uint8_t(CellClass::Occupied)) {
              ASSERT_GT((c.x - x) * (c.x - x) + (c.y - y) * (c.y - y), 4);
            }
          }
        }
      }
      const auto wps = simplify_path(g, *path, 100);
      ASSERT_FALSE(wps.empty());
      EXPECT_EQ(wps.back(), (Cell{27, 25}));
      EXPECT_LE(wps.size(), 4u);
      Cell prev{3, 3};
      for (const Cell& c : wps) {
        EXPECT_TRUE(line_of_sight(g, prev, c));
        prev = c;
      }
    }
  }
}

TEST(Planner, StraightPathSimplifiesToGoal) {
  PlannerGrid g;
  g.width = 10;
  g.height = 10;
  g.blocked.assign(100, 0);
  const auto path = plan_astar(g, Cell{0, 0}, Cell{9, 4});
  ASSERT_TRUE(path);
  EXPECT_EQ(simplify_path(g, *path, 8), (std::vector<Cell>{{9, 4}}));
  EXPECT_TRUE(simplify_path(g, std::vector<Cell>{{1, 1}}, 8).empty());
}

TEST(Planner, StartInsideInflationMayLeave) {
  std::vector<uint8_t> cls(100, uint8_t(CellClass::Free));
  cls[5 * 10 + 5] = uint8_t(CellClass::Occupied);
  const ClassGridView v{cls.data(), 10, 10, 0, 0};
  const PlannerGrid g = make_inflated_grid(v, 1.5, true);
  ASSERT_FALSE(g.free(Cell{6, 5}));
  // (6,5) -> (7,5) is blocked too (distance 2 > 1.5? no: 2 > 1.5 so (7,5) is free).
  const auto path = plan_astar(g, Cell{6, 5}, Cell{9, 9});
  ASSERT_TRUE(path);
}

}  // namespace
}  // namespace hm::mapping
