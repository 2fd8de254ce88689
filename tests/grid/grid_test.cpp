// Grid window: cell codes and saturation, scrolling with strips emitted exactly once (every cell
// tracked against a std::map reference), restore, decay, GRO, torus-independent hash.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <utility>
#include <vector>

#include "hm/core/grid.hpp"
#include "hm/core/himm.hpp"

namespace {

using Cell = std::pair<int, int>;

TEST(GridCodes, SaturatesAtBothBounds) {
  // Independent model: count in [0, ceiling], unknown distinct from 0.
  uint8_t code = hm::kCodeUnknown;
  code = hm::himm_dec(code);
  EXPECT_EQ(code, hm::kCodeFree);
  EXPECT_EQ(hm::count_from_code(code), 0);
  for (int i = 0; i < 5; ++i) code = hm::himm_dec(code);
  EXPECT_EQ(code, hm::kCodeFree) << "lower bound holds";
  int model = 0;
  for (int i = 0; i < 20; ++i) {
    code = hm::himm_inc(code);
    model = std::min(model + hm::kGridInc, static_cast<int>(hm::kGridCeiling));
    EXPECT_EQ(hm::count_from_code(code), model);
  }
  EXPECT_EQ(code, hm::kCodeMax);
  EXPECT_LE(code, 15) << "fits a nibble";
  for (int i = 0; i < 40; ++i) {
    code = hm::himm_dec(code);
    model = std::max(model - hm::kGridDec, 0);
    EXPECT_EQ(hm::count_from_code(code), model);
  }
  EXPECT_EQ(hm::himm_inc(hm::kCodeUnknown), hm::code_from_count(hm::kGridInc));
  EXPECT_EQ(hm::himm_decay(hm::kCodeUnknown), hm::kCodeUnknown);
  EXPECT_EQ(hm::himm_decay(hm::kCodeFree), hm::kCodeFree);
  EXPECT_EQ(hm::himm_decay(hm::code_from_count(5)), hm::code_from_count(4));
}

TEST(Grid, SetAndReadEveryCell) {
  hm::Grid<10, 6> grid(-3, 7);
  hm::GridView& g = grid.view();
  EXPECT_EQ((hm::Grid<10, 6>::kBytes), 30);
  for (int y = 7; y < 13; ++y)
    for (int x = -3; x < 7; ++x)
      ASSERT_EQ(g.set_code(int16_t(x), int16_t(y), uint8_t((x * 7 + y * 3) & 15)), hm::Status::Ok);
  for (int y = 7; y < 13; ++y)
    for (int x = -3; x < 7; ++x) EXPECT_EQ(g.code_at(int16_t(x), int16_t(y)), (x * 7 + y * 3) & 15);
  EXPECT_EQ(g.set_code(7, 7, 1), hm::Status::OutOfWindow);
  EXPECT_EQ(g.set_code(-4, 7, 1), hm::Status::OutOfWindow);
  EXPECT_EQ(g.code_at(0, 13), hm::kCodeUnknown);
}

struct Collected {
  std::vector<hm::EvictedStrip> strips;
  int refuse_after = -1;
};

hm::Status collect(void* ctx, const hm::EvictedStrip& s) {
  auto* c = static_cast<Collected*>(ctx);
  if (c->refuse_after == 0) return hm::Status::Full;
  if (c->refuse_after > 0) --c->refuse_after;
  c->strips.push_back(s);
  return hm::Status::Ok;
}

// Scrolls in every direction (single steps, diagonals, jumps beyond the window) and checks that
// each observed cell that leaves the window is emitted exactly once with its code, and that
// nothing else is emitted as observed.
TEST(GridScroll, StripsEmittedExactlyOnceInAllDirections) {
  constexpr int W = 12, H = 8;
  hm::Grid<W, H> grid(0, 0);
  hm::GridView& g = grid.view();
  std::map<Cell, uint8_t> window;  // reference content of observed cells in the window
  std::map<Cell, int> emitted;     // how often each observed cell left
  std::map<Cell, int> departures;  // how often the reference says it left
  std::mt19937 rng(7);
  auto fill = [&]() {
    for (int i = 0; i < 20; ++i) {
      const int x = g.origin_x() + int(rng() % W), y = g.origin_y() + int(rng() % H);
      const uint8_t code = uint8_t(1 + rng() % 15);
      ASSERT_EQ(g.set_code(int16_t(x), int16_t(y), code), hm::Status::Ok);
      window[{x, y}] = code;
    }
  };
  const std::vector<std::pair<int, int>> moves = {
      {1, 0},   {0, 1},  {-1, 0},  {0, -1},   {3, 2},  {-2, 5}, {-7, -3}, {1, 1},
      {-1, -1}, {25, 0}, {0, -30}, {-13, 17}, {5, -5}, {0, 0},  {11, 7},  {-12, -8}};
  for (int round = 0; round < 3; ++round) {
    for (auto [dx, dy] : moves) {
      fill();
      const int ox = g.origin_x(), oy = g.origin_y();
      const int nx = ox + dx, ny = oy + dy;
      // Reference: x first, then y; a cell leaves when it is outside the new window.
      Collected c;
      ASSERT_EQ(g.scroll_to(int16_t(nx), int16_t(ny), collect, &c), hm::Status::Ok);
      EXPECT_EQ(g.origin_x(), nx);
      EXPECT_EQ(g.origin_y(), ny);
      std::map<Cell, uint8_t> stay;
      for (auto& [cell, code] : window) {
        const bool inside =
            cell.first >= nx && cell.first < nx + W && cell.second >= ny && cell.second < ny + H;
        if (inside) {
          stay[cell] = code;
        } else {
          ++departures[cell];
        }
      }
      for (const auto& s : c.strips) {
        EXPECT_EQ(s.len, s.axis == hm::kStripAlongX ? W : H);
        for (uint8_t i = 0; i < s.len; ++i) {
          const uint8_t code = hm::strip_code(s, i);
          const Cell cell = s.axis == hm::kStripAlongX ? Cell{s.x0_cells + i, s.y0_cells}
                                                       : Cell{s.x0_cells, s.y0_cells + i};
          if (code == hm::kCodeUnknown) {
            EXPECT_EQ(window.count(cell), 0u) << "observed cell reported unknown";
            continue;
          }
          ASSERT_EQ(window.count(cell), 1u) << cell.first << "," << cell.second;
          EXPECT_EQ(window[cell], code);
          ++emitted[cell];
        }
      }
      window = stay;
      // Every cell of the new window reads back as the reference says.
      for (int y = ny; y < ny + H; ++y)
        for (int x = nx; x < nx + W; ++x) {
          const auto it = window.find({x, y});
          EXPECT_EQ(g.code_at(int16_t(x), int16_t(y)), it == window.end() ? 0 : it->second);
        }
    }
  }
  EXPECT_EQ(emitted, departures);
  EXPECT_GT(departures.size(), 100u);
}

TEST(GridScroll, RefusedStripStopsWithoutLoss) {
  hm::Grid<8, 8> grid(0, 0);
  hm::GridView& g = grid.view();
  for (int x = 0; x < 8; ++x) g.set_code(int16_t(x), int16_t(x), 5);
  Collected c;
  c.refuse_after = 2;
  EXPECT_EQ(g.scroll_to(5, 0, collect, &c), hm::Status::Full);
  EXPECT_EQ(g.origin_x(), 2);
  EXPECT_EQ(c.strips.size(), 2u);
  EXPECT_EQ(g.code_at(2, 2), 5) << "refused column still in the window";
  c.refuse_after = -1;
  EXPECT_EQ(g.scroll_to(5, 0, collect, &c), hm::Status::Ok);
  EXPECT_EQ(c.strips.size(), 5u);
  EXPECT_EQ(c.strips[2].x0_cells, 2);
}

TEST(GridScroll, RestoreFillsOnlyUnobservedCells) {
  hm::Grid<8, 8> grid(0, 0);
  hm::GridView& g = grid.view();
  for (int y = 0; y < 8; ++y) g.set_code(0, int16_t(y), uint8_t(2 + y));
  Collected c;
  g.scroll_to(1, 0, collect, &c);
  ASSERT_EQ(c.strips.size(), 1u);
  EXPECT_EQ(g.code_at(0, 3), hm::kCodeUnknown);
  g.scroll_to(0, 0, collect, &c);
  EXPECT_EQ(g.code_at(0, 3), hm::kCodeUnknown) << "re-entered area starts from no evidence";
  g.set_code(0, 4, 1);  // observed again before the bridge answered
  EXPECT_EQ(g.restore_strip(c.strips[0]), hm::Status::Ok);
  EXPECT_EQ(g.code_at(0, 3), 5);
  EXPECT_EQ(g.code_at(0, 4), 1) << "newer observation wins";
  hm::EvictedStrip far = c.strips[0];
  far.x0_cells = 100;
  EXPECT_EQ(g.restore_strip(far), hm::Status::OutOfWindow);
  far.axis = 7;
  EXPECT_EQ(g.restore_strip(far), hm::Status::Invalid);
}

TEST(Grid, DecayMovesCountsTowardFree) {
  hm::Grid<8, 4> grid(0, 0);
  hm::GridView& g = grid.view();
  g.set_code(1, 1, hm::code_from_count(3));
  g.set_code(2, 1, hm::kCodeFree);
  g.decay();
  EXPECT_EQ(g.code_at(1, 1), hm::code_from_count(2));
  EXPECT_EQ(g.code_at(2, 1), hm::kCodeFree);
  EXPECT_EQ(g.code_at(3, 1), hm::kCodeUnknown);
  g.decay();
  g.decay();
  g.decay();
  EXPECT_EQ(g.code_at(1, 1), hm::kCodeFree);
}

TEST(Grid, DecayEveryNTicksWhenEnabled) {
  hm::Grid<8, 4> grid(0, 0);
  hm::GridView& g = grid.view();
  EXPECT_EQ(g.decay_period(), hm::kGridDecayTicks);
  EXPECT_EQ(hm::kGridDecayTicks, 0) << "off by default";
  g.set_code(1, 1, hm::code_from_count(2));
  for (int i = 0; i < 50; ++i) EXPECT_FALSE(g.tick());
  EXPECT_EQ(g.code_at(1, 1), hm::code_from_count(2));
  g.set_decay_period(5);
  int decays = 0;
  for (int i = 1; i <= 12; ++i) {
    const bool d = g.tick();
    EXPECT_EQ(d, i % 5 == 0) << "tick " << i;
    decays += d;
  }
  EXPECT_EQ(decays, 2);
  EXPECT_EQ(g.code_at(1, 1), hm::kCodeFree);
}

TEST(Grid, GrowthRateOperatorAddsHalfTheNeighbours) {
  hm::Grid<8, 8> grid(0, 0);
  hm::GridView& g = grid.view();
  g.set_code(3, 3, hm::code_from_count(2));
  g.set_code(2, 3, hm::code_from_count(3));
  g.set_code(4, 4, hm::code_from_count(4));
  g.set_code(2, 2, hm::kCodeFree);
  ASSERT_EQ(g.grow(3, 3), hm::Status::Ok);
  // Reference: 2 + (3 + 4 + 0) / 2 = 5 (shift 1 = weight 1/2).
  EXPECT_EQ(hm::count_from_code(g.code_at(3, 3)),
            std::min<int>(2 + (7 >> hm::kGridGroShift), hm::kGridCeiling));
  EXPECT_EQ(g.grow(50, 3), hm::Status::OutOfWindow);
  g.set_code(5, 5, hm::code_from_count(hm::kGridCeiling));
  g.set_code(5, 6, hm::code_from_count(hm::kGridCeiling));
  g.set_code(6, 6, hm::code_from_count(hm::kGridCeiling));
  g.grow(5, 5);
  EXPECT_EQ(g.code_at(5, 5), hm::kCodeMax) << "saturates";
}

TEST(Grid, HashIgnoresTorusRotation) {
  // Same world content reached through different scroll histories hashes the same.
  hm::Grid<8, 6> a(10, 10), b(3, 4);
  Collected c;
  b.view().scroll_to(10, 10, collect, &c);
  a.view().scroll_to(13, 11, collect, &c);
  b.view().scroll_to(13, 11, collect, &c);
  for (int i = 0; i < 20; ++i) {
    const int16_t x = int16_t(13 + (i * 5) % 8), y = int16_t(11 + (i * 3) % 6);
    a.view().set_code(x, y, uint8_t(1 + i % 15));
    b.view().set_code(x, y, uint8_t(1 + i % 15));
  }
  EXPECT_EQ(a.view().hash(), b.view().hash());
  a.view().set_code(13, 11, 9);
  EXPECT_NE(a.view().hash(), b.view().hash());
}

}  // namespace
