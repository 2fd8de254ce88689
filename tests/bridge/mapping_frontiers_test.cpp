// Frontier detection: hand-made maps, and incremental == full == naive on random update sequences.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "hm/bridge/mapping/frontiers.hpp"
#include "hm/bridge/mapping/global_map.hpp"

namespace hm::mapping {
namespace {

constexpr uint8_t U = 0;
constexpr uint8_t F = 1;
constexpr uint8_t O = 2;

// A class grid from text rows (top row first): '.' free, '#' occupied, '?' unknown.
struct TextGrid {
  std::vector<uint8_t> cells;
  int32_t w = 0;
  int32_t h = 0;
  explicit TextGrid(const std::vector<std::string>& rows) {
    h = int32_t(rows.size());
    w = int32_t(rows[0].size());
    cells.resize(size_t(w * h));
    for (int32_t r = 0; r < h; ++r) {
      for (int32_t x = 0; x < w; ++x) {
        const char ch = rows[size_t(r)][size_t(x)];
        cells[size_t((h - 1 - r) * w + x)] = ch == '.' ? F : (ch == '#' ? O : U);
      }
    }
  }
  ClassGridView view(int32_t ox = 0, int32_t oy = 0) const {
    return ClassGridView{cells.data(), w, h, ox, oy};
  }
};

TEST(Frontiers, RoomWithOpenDoor) {
  const TextGrid g({
      "????????",
      "?######?",
      "?#....#?",
      "?#....#?",
      "?#.....?",  // door on the right at row 4 (y = 3)
      "?######?",
      "????????",
  });
  for (auto fs : {detect_frontiers_full(g.view(-4, 10)), detect_frontiers_naive(g.view(-4, 10))}) {
    ASSERT_EQ(fs.size(), 1u);
    // Only the door cell (x = 6) touches unknown (x = 7) through a side.
    ASSERT_EQ(fs[0].cells.size(), 1u);
    EXPECT_EQ(fs[0].cells[0], (Cell{-4 + 6, 10 + 2}));
  }
}

TEST(Frontiers, FourNeighbourRuleAndEightConnectedGrouping) {
  const TextGrid g({
      "?.....",  // row y=4
      "#.##..",
      "..#?#.",  // y=2: unknown pocket at x=3 surrounded
      "..###.",
      "......",  // y=0: bottom edge counts as unknown outside
  });
  const auto fs = detect_frontiers_full(g.view());
  const auto naive = detect_frontiers_naive(g.view());
  EXPECT_EQ(fs, naive);
  // Border cells are frontier cells (outside = unknown), so the outline forms one component.
  size_t total = 0;
  for (const auto& f : fs) {
    total += f.cells.size();
  }
  // Free cells not on the border and without an unknown side neighbour:
  // (1,1),(1,2),(1,3),(4,3),(4,1)... count by brute force from the definition instead.
  size_t expected = 0;
  for (int32_t y = 0; y < g.h; ++y) {
    for (int32_t x = 0; x < g.w; ++x) {
      if (g.cells[size_t(y * g.w + x)] != F) {
        continue;
      }
      bool fr = false;
      const int32_t d[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
      for (const auto& k : d) {
        const int32_t nx = x + k[0];
        const int32_t ny = y + k[1];
        fr =
            fr || nx < 0 || ny < 0 || nx >= g.w || ny >= g.h || g.cells[size_t(ny * g.w + nx)] == U;
      }
      expected += fr ? 1 : 0;
    }
  }
  EXPECT_EQ(total, expected);
  EXPECT_EQ(fs.size(), 1u);
}

TEST(Frontiers, DiagonalUnknownIsNotAFrontierButGroupsDiagonally) {
  const TextGrid g({
      "#####",
      "#?#.#",
      "##.##",  // (2,2) touches unknown (1,3) only diagonally
      "#####",
  });
  EXPECT_TRUE(detect_frontiers_full(g.view()).empty());
  const TextGrid g2({
      "######",
      "#.?#.#",
      "##.?##",  // (1,2) and (2,1) are frontier cells, diagonal to each other; (4,2) apart
      "######",
  });
  const auto fs = detect_frontiers_full(g2.view());
  ASSERT_EQ(fs.size(), 1u);
  EXPECT_EQ(fs[0].cells.size(), 2u);
  EXPECT_EQ(fs, detect_frontiers_naive(g2.view()));
  EXPECT_DOUBLE_EQ(fs[0].centroid_x_cells, 1.5);
  EXPECT_DOUBLE_EQ(fs[0].centroid_y_cells, 1.5);
}

TEST(Frontiers, TwoSeparateFrontiersSortedByFirstCell) {
  const TextGrid g({
      "##########",
      "?....#...?",
      "##########",
  });
  const auto fs = detect_frontiers_full(g.view());
  ASSERT_EQ(fs.size(), 2u);
  EXPECT_EQ(fs[0].cells, (std::vector<Cell>{{1, 1}}));
  EXPECT_EQ(fs[1].cells, (std::vector<Cell>{{8, 1}}));
}

void expect_same(const std::vector<Frontier>& a, const std::vector<Frontier>& b,
                 const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].cells, b[i].cells) << what << " frontier " << i;
    ASSERT_EQ(a[i].centroid_x_cells, b[i].centroid_x_cells) << what;
    ASSERT_EQ(a[i].centroid_y_cells, b[i].centroid_y_cells) << what;
  }
}

// Random blobs of free / occupied / unknown, then random batches of changes (sweeps: a small
// window of cells set to one class, plus scattered single cells and no-op "changes").
TEST(Frontiers, IncrementalMatchesFullOnRandomUpdateSequences) {
  for (uint32_t seed = 1; seed <= 60; ++seed) {
    std::mt19937 rng(seed);
    const int32_t w = 20 + int32_t(rng() % 30);
    const int32_t h = 15 + int32_t(rng() % 30);
    std::vector<uint8_t> cells(size_t(w * h), U);
    auto rnd = [&](int32_t n) { return int32_t(rng() % uint32_t(n)); };
    for (int i = 0; i < 8; ++i) {
      const int32_t cx = rnd(w);
      const int32_t cy = rnd(h);
      const int32_t r = 1 + rnd(8);
      const uint8_t k = uint8_t(rnd(3));
      for (int32_t y = std::max(0, cy - r); y < std::min(h, cy + r); ++y) {
        for (int32_t x = std::max(0, cx - r); x < std::min(w, cx + r); ++x) {
          cells[size_t(y * w + x)] = k;
        }
      }
    }
    const ClassGridView view{cells.data(), w, h, -int32_t(seed), 7};
    IncrementalFrontiers inc;
    inc.rebuild(view);
    expect_same(inc.frontiers(), detect_frontiers_full(view),
                "rebuild seed " + std::to_string(seed));
    for (int step = 0; step < 120; ++step) {
      std::vector<Cell> changed;
      const int32_t cx = rnd(w);
      const int32_t cy = rnd(h);
      const int32_t r = rnd(4);
      for (int32_t y = std::max(0, cy - r); y <= std::min(h - 1, cy + r); ++y) {
        for (int32_t x = std::max(0, cx - r); x <= std::min(w - 1, cx + r); ++x) {
          if (rnd(3) == 0) {
            continue;
          }
          const uint8_t k = uint8_t(rnd(3));
          if (cells[size_t(y * w + x)] != k || rnd(4) == 0) {
            cells[size_t(y * w + x)] = k;
            changed.push_back(Cell{view.origin_x + x, view.origin_y + y});
          }
        }
      }
      for (int i = rnd(4); i > 0; --i) {
        const int32_t x = rnd(w);
        const int32_t y = rnd(h);
        cells[size_t(y * w + x)] = uint8_t(rnd(3));
        changed.push_back(Cell{view.origin_x + x, view.origin_y + y});
        changed.push_back(Cell{view.origin_x + x, view.origin_y + y});  // repeats are allowed
      }
      inc.update(view, changed);
      const auto full = detect_frontiers_full(view);
      const std::string what = "seed " + std::to_string(seed) + " step " + std::to_string(step);
      expect_same(inc.frontiers(), full, what);
      size_t n = 0;
      for (const auto& f : full) {
        n += f.cells.size();
      }
      ASSERT_EQ(inc.frontier_cell_count(), n) << what;
      ASSERT_EQ(inc.frontier_count(), full.size()) << what;
      if (step % 10 == 0) {
        expect_same(detect_frontiers_naive(view), full, "naive " + what);
      }
    }
  }
}

// The same through a growing GlobalMap: sonar readings, class-change log, geometry changes.
TEST(Frontiers, IncrementalFollowsGlobalMapGrowth) {
  MapConfig cfg;
  cfg.chunk_cells = 16;
  GlobalMap map(cfg);
  IncrementalFrontiers inc;
  uint64_t version = ~uint64_t(0);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 300; ++i) {
    SonarReading rd;
    rd.x_m = 2.0 * u(rng);
    rd.y_m = 2.0 * u(rng);
    rd.theta_rad = 3.14159 * u(rng);
    rd.range_m = 0.3 + 1.2 * (u(rng) + 1.0);
    rd.half_angle_rad = 0.2;
    rd.echo = u(rng) > -0.6;
    map.integrate_sonar(rd);
    const auto changes = map.take_class_changes();
    if (map.geometry_version() != version) {
      inc.rebuild(map.class_view());
      version = map.geometry_version();
    } else {
      inc.update(map.class_view(), changes);
    }
    expect_same(inc.frontiers(), detect_frontiers_full(map.class_view()),
                "reading " + std::to_string(i));
  }
  EXPECT_GT(inc.frontier_count(), 0u);
}

}  // namespace
}  // namespace hm::mapping
