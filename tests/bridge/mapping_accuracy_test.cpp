// Accuracy scoring on hand-made truth/estimate pairs with hand-computed answers.
#include <gtest/gtest.h>

#include <random>

#include "hm/bridge/mapping/accuracy.hpp"
#include "hm/bridge/mapping/coverage_probe.hpp"

namespace hm::mapping {
namespace {

constexpr uint8_t U = uint8_t(CellClass::Unknown);
constexpr uint8_t F = uint8_t(CellClass::Free);
constexpr uint8_t O = uint8_t(CellClass::Occupied);

// 10 x 10 truth at 0.1 m: a wall ring around 8 x 8 free cells. Observable: 64 free, 36 occupied
// (every ring cell, corners included, is 8-adjacent to the interior).
TruthGrid room() {
  TruthGrid t;
  t.width = 10;
  t.height = 10;
  t.resolution_m = 0.1;
  t.cells.assign(100, F);
  for (int32_t i = 0; i < 10; ++i) {
    t.cells[size_t(i)] = O;
    t.cells[size_t(90 + i)] = O;
    t.cells[size_t(i * 10)] = O;
    t.cells[size_t(i * 10 + 9)] = O;
  }
  return t;
}

struct Estimate {
  std::vector<uint8_t> cells;
  int32_t w;
  int32_t h;
  ClassGridView view() const { return ClassGridView{cells.data(), w, h, 0, 0}; }
  uint8_t& at(int32_t x, int32_t y) { return cells[size_t(y * w + x)]; }
};

const Point2 kStart{0.45, 0.45};

TEST(Accuracy, PerfectEstimate) {
  const TruthGrid t = room();
  const Estimate e{t.cells, 10, 10};
  const AccuracyResult r = score_map(e.view(), 0.1, t, kStart);
  EXPECT_EQ(r.observable_free, 64);
  EXPECT_EQ(r.observable_occupied, 36);
  EXPECT_DOUBLE_EQ(r.coverage, 1.0);
  EXPECT_DOUBLE_EQ(r.accuracy, 1.0);
  EXPECT_DOUBLE_EQ(r.occupied_recall, 1.0);
  EXPECT_DOUBLE_EQ(r.occupied_precision, 1.0);
  EXPECT_DOUBLE_EQ(r.walls_as_free, 0.0);
}

TEST(Accuracy, HalfExploredWithLeftWall) {
  const TruthGrid t = room();
  Estimate e{std::vector<uint8_t>(100, U), 10, 10};
  for (int32_t y = 0; y < 10; ++y) {
    e.at(0, y) = O;
  }
  for (int32_t y = 1; y <= 8; ++y) {
    for (int32_t x = 1; x <= 4; ++x) {
      e.at(x, y) = F;
    }
  }
  const AccuracyResult r = score_map(e.view(), 0.1, t, kStart);
  EXPECT_DOUBLE_EQ(r.coverage, 0.5);
  EXPECT_DOUBLE_EQ(r.accuracy, 1.0);
  EXPECT_DOUBLE_EQ(r.occupied_recall, 12.0 / 36.0);  // left wall + (1,0) and (1,9)
  EXPECT_DOUBLE_EQ(r.occupied_precision, 1.0);
  EXPECT_EQ(r.estimated_occupied, 10);
}

TEST(Accuracy, WallAsFreeAndPhantomObstacle) {
  const TruthGrid t = room();
  Estimate e{t.cells, 10, 10};
  e.at(5, 0) = F;
  e.at(5, 5) = O;
  const AccuracyResult r = score_map(e.view(), 0.1, t, kStart);
  EXPECT_DOUBLE_EQ(r.walls_as_free, 1.0 / 36.0);
  EXPECT_DOUBLE_EQ(r.accuracy, 0.98);
  EXPECT_DOUBLE_EQ(r.coverage, 1.0);
  EXPECT_DOUBLE_EQ(r.occupied_recall, 1.0);  // (5,0)'s neighbours are occupied
  EXPECT_DOUBLE_EQ(r.occupied_precision, 35.0 / 36.0);
}

TEST(Accuracy, OneCellToleranceForShiftedWall) {
  const TruthGrid t = room();
  Estimate e{t.cells, 10, 10};
  for (int32_t y = 0; y < 10; ++y) {
    e.at(0, y) = U;
  }
  for (int32_t y = 1; y <= 8; ++y) {
    e.at(1, y) = O;
  }
  const AccuracyResult r = score_map(e.view(), 0.1, t, kStart);
  EXPECT_DOUBLE_EQ(r.coverage, 1.0);
  EXPECT_DOUBLE_EQ(r.accuracy, 82.0 / 90.0);
  EXPECT_DOUBLE_EQ(r.occupied_recall, 1.0);
  EXPECT_DOUBLE_EQ(r.occupied_precision, 1.0);
  EXPECT_EQ(r.estimated_occupied, 34);
}

TEST(Accuracy, CoarserEstimateIsScoredPerTruthCell) {
  const TruthGrid t = room();
  // 0.2 m estimate: a coarse cell is occupied when any of its 2 x 2 truth cells is.
  Estimate e{std::vector<uint8_t>(25, F), 5, 5};
  for (int32_t y = 0; y < 10; ++y) {
    for (int32_t x = 0; x < 10; ++x) {
      if (t.cells[size_t(y * 10 + x)] == O) {
        e.at(x / 2, y / 2) = O;
      }
    }
  }
  const AccuracyResult r = score_map(e.view(), 0.2, t, kStart);
  EXPECT_DOUBLE_EQ(r.accuracy, 0.72);  // the 28 free cells next to the walls share wall cells
  EXPECT_DOUBLE_EQ(r.coverage, 1.0);
  EXPECT_DOUBLE_EQ(r.occupied_recall, 1.0);
  EXPECT_DOUBLE_EQ(r.occupied_precision, 1.0);
}

TEST(Accuracy, UnreachableRoomPartIsNotObservable) {
  TruthGrid t = room();
  for (int32_t y = 1; y <= 8; ++y) {
    t.cells[size_t(y * 10 + 5)] = O;  // a wall splits the room; the right part is unreachable
  }
  const Estimate e{std::vector<uint8_t>(100, U), 10, 10};
  const AccuracyResult r = score_map(e.view(), 0.1, t, kStart);
  EXPECT_EQ(r.observable_free, 32);
  EXPECT_EQ(r.observable_occupied, 28);  // columns x=0 and x=5 (2 * 10), rows 0 and 9 at x=1..4 (8)
}

// The counts layer's classes: code 0 never observed, code k = HIMM count k - 1; Free at count 0,
// Occupied from count 3 (one echo's +3), Unknown for the contested counts 1 and 2.
TEST(Accuracy, CountsLayerClassesFollowTheHimmRule) {
  const GlobalMap m;
  EXPECT_EQ(m.class_of_count_code(0), CellClass::Unknown);
  EXPECT_EQ(m.class_of_count_code(1), CellClass::Free);
  EXPECT_EQ(m.class_of_count_code(2), CellClass::Unknown);
  EXPECT_EQ(m.class_of_count_code(3), CellClass::Unknown);
  for (uint8_t code = 4; code <= 15; ++code) {
    EXPECT_EQ(m.class_of_count_code(code), CellClass::Occupied) << int(code);
  }
  MapConfig strict;
  strict.counts_occupied = 7;
  strict.counts_free_below = 2;
  const GlobalMap s(strict);
  EXPECT_EQ(s.class_of_count_code(2), CellClass::Free);
  EXPECT_EQ(s.class_of_count_code(7), CellClass::Unknown);
  EXPECT_EQ(s.class_of_count_code(8), CellClass::Occupied);
  EXPECT_EQ(s.count_class(Cell{100, 100}), CellClass::Unknown) << "outside the allocation";
}

// The room's HIMM counts as the bridge holds them, scored with the log-odds layer's metric: an
// erased wall cell (count 0), a contested wall cell (count 2), a phantom obstacle at the ceiling,
// a contested free cell (count 1).
TEST(Accuracy, CountsLayerIsScoredWithTheSameMetric) {
  const TruthGrid t = room();
  MapConfig cfg;
  cfg.resolution_m = 0.1;
  GlobalMap m(cfg);
  for (int32_t y = 0; y < 10; ++y) {
    for (int32_t x = 0; x < 10; ++x) {
      m.set_count_code(Cell{x, y}, t.cells[size_t(y * 10 + x)] == O ? 4 : 1);
    }
  }
  m.set_count_code(Cell{5, 0}, 1);
  m.set_count_code(Cell{0, 5}, 3);
  m.set_count_code(Cell{5, 5}, 15);
  m.set_count_code(Cell{3, 3}, 2);
  const AccuracyResult r = score_counts(m, t, kStart);
  EXPECT_DOUBLE_EQ(r.coverage, 63.0 / 64.0);
  EXPECT_DOUBLE_EQ(r.accuracy, 96.0 / 98.0);
  EXPECT_DOUBLE_EQ(r.occupied_recall, 1.0);  // both altered wall cells have occupied neighbours
  EXPECT_DOUBLE_EQ(r.occupied_precision, 34.0 / 35.0);
  EXPECT_DOUBLE_EQ(r.walls_as_free, 1.0 / 36.0);
  EXPECT_EQ(r.estimated_occupied, 35);
  const AccuracyResult logodds = score_map(m, t, kStart);
  EXPECT_EQ(logodds.estimated_occupied, 0) << "the log-odds layer is untouched";
  EXPECT_DOUBLE_EQ(logodds.coverage, 0.0);
}

TEST(Accuracy, StartInWallGivesZeros) {
  const TruthGrid t = room();
  const Estimate e{t.cells, 10, 10};
  const AccuracyResult r = score_map(e.view(), 0.1, t, Point2{0.05, 0.05});
  EXPECT_EQ(r.observable_free, 0);
  EXPECT_EQ(r.coverage, 0.0);
}

TEST(CoverageProbe, AgreesWithScoreMap) {
  // A random truth at 2 cm (walls, islands, an unreachable part) and a random 5 cm estimate.
  std::mt19937 rng(3);
  TruthGrid t;
  t.width = 120;
  t.height = 90;
  t.resolution_m = 0.02;
  t.cells.assign(size_t(t.width * t.height), F);
  for (auto& c : t.cells) c = rng() % 9 == 0 ? O : F;
  for (int32_t y = 0; y < t.height; ++y)
    t.cells[size_t(y * t.width + 80)] = O;  // x >= 80 unreachable
  GlobalMap map;
  for (int32_t y = -2; y < 40; ++y) {
    for (int32_t x = -2; x < 50; ++x) {
      const auto r = rng() % 3;
      if (r != 0) map.add_logodds(Cell{x, y}, r == 1 ? -3.0 : 3.0);
    }
  }
  const Point2 start{0.51, 0.51};
  t.cells[size_t(25 * t.width + 25)] = F;
  const CoverageProbe probe(t, map.resolution_m(), start);
  const AccuracyResult r = score_map(map, t, start);
  EXPECT_EQ(probe.observable_free(), r.observable_free);
  EXPECT_DOUBLE_EQ(probe.coverage(map), r.coverage);
  EXPECT_EQ(CoverageProbe(t, 0.05, Point2{1.61, 0.51}).coverage(map), 0.0);  // start in the wall
}

}  // namespace
}  // namespace hm::mapping
