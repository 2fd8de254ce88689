// Map traffic helpers of the app: the strip retransmission queue and block-checksum deltas, the
// latter against a brute-force "bridge" that applies every delta and must end up with exactly the
// window's observed cells.
#include <gtest/gtest.h>

#include <cstring>

#include <map>
#include <random>
#include <utility>

#include "hm/app/delta_tracker.hpp"
#include "hm/app/strip_queue.hpp"
#include "hm/core/grid.hpp"
#include "hm/core/himm.hpp"

namespace {

using hm::app::QueuedStrip;
using hm::app::StripQueue;

hm::EvictedStrip make_strip(int16_t x0, uint8_t len, uint8_t axis, uint8_t fill) {
  hm::EvictedStrip s{};
  s.x0_cells = x0;
  s.y0_cells = -3;
  s.axis = axis;
  s.len = len;
  for (auto& b : s.packed) b = fill;
  return s;
}

TEST(StripQueue, ResendUntilAck) {
  StripQueue q;
  q.clear();
  uint16_t dropped = 0;
  ASSERT_EQ(q.push(make_strip(5, 7, hm::kStripAlongY, 0xAB), &dropped), hm::Status::Ok);
  const QueuedStrip* s = q.due(0, 500);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->seq, 0u);
  EXPECT_EQ(s->len, 7u);
  EXPECT_EQ(s->packed[3], 0x0Bu);  // odd length: the unused high nibble is cleared
  EXPECT_EQ(s->packed[2], 0xABu);
  q.mark_sent(s, 1000);
  EXPECT_EQ(q.due(1499, 500), nullptr);
  ASSERT_NE(q.due(1500, 500), nullptr);
  hm::proto::GridStrip m{};
  StripQueue::to_message(*s, &m);
  EXPECT_EQ(m.strip_seq, 0u);
  EXPECT_EQ(m.origin_x_cells, 5);
  EXPECT_EQ(m.origin_y_cells, -3);
  EXPECT_EQ(m.axis, static_cast<uint8_t>(hm::proto::StripAxis::Column));
  EXPECT_EQ(m.length_cells, 7u);
  EXPECT_TRUE(q.ack(0));
  EXPECT_FALSE(q.ack(0));
  EXPECT_EQ(q.due(5000, 500), nullptr);
  EXPECT_EQ(q.size(), 0u);
}

// The queue across a reset (it lives in .noinit RAM on the board): a watchdog reset keeps its
// strips, all to be sent again, and its numbering; a power-on, a damaged byte or RAM never written
// give an empty queue numbered from 0.
TEST(StripQueue, RestoreKeepsStripsAndNumberingOnlyWhenIntactAfterAWatchdogReset) {
  StripQueue q;
  q.clear();
  uint16_t dropped = 0;
  ASSERT_EQ(q.push(make_strip(5, 7, hm::kStripAlongY, 0xAB), &dropped), hm::Status::Ok);
  ASSERT_EQ(q.push(make_strip(6, 9, hm::kStripAlongX, 0x12), &dropped), hm::Status::Ok);
  ASSERT_EQ(q.push(make_strip(7, 4, hm::kStripAlongX, 0x34), &dropped), hm::Status::Ok);
  EXPECT_TRUE(q.ack(1));
  q.mark_sent(q.due(0, 500), 100);  // strip 0 sent: a restored queue sends it again anyway
  const StripQueue before = q;
  EXPECT_TRUE(q.restore(hm::proto::kResetWatchdog));
  EXPECT_EQ(q.size(), 2u);
  EXPECT_EQ(q.next_seq(), 3u);
  const QueuedStrip* s = q.due(100, 500);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->seq, 0u);  // resent at once, oldest first
  EXPECT_EQ(s->packed[2], 0xABu);
  q.mark_sent(s, 100);
  s = q.due(100, 500);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->seq, 2u);
  ASSERT_EQ(q.push(make_strip(8, 4, hm::kStripAlongX, 0x56), &dropped), hm::Status::Ok);
  EXPECT_EQ(q.next_seq(), 4u);  // numbering goes on

  StripQueue power = before;
  EXPECT_FALSE(power.restore(hm::proto::kResetPowerOn | hm::proto::kResetBrownOut));
  EXPECT_EQ(power.size(), 0u);
  EXPECT_EQ(power.next_seq(), 0u);

  // One flipped bit in any byte the queue seals (everything up to and including its CRC) is
  // caught; only trailing padding, if the host has any, may change freely.
  const size_t sealed = StripQueue::sealed_bytes();
  size_t kept_damaged = 0;
  for (size_t i = 0; i < sealed; ++i) {
    StripQueue t = before;
    uint8_t* raw = reinterpret_cast<uint8_t*>(&t);
    raw[i] = static_cast<uint8_t>(raw[i] ^ 0x01u);  // bit 0: a bool stays a valid bool
    kept_damaged += t.restore(hm::proto::kResetWatchdog) ? 1u : 0u;
  }
  EXPECT_EQ(kept_damaged, 0u) << "a queue with a flipped bit was restored";

  StripQueue never;
  memset(&never, 0, sizeof(never));  // .noinit after a reset of a board that never wrote it
  EXPECT_FALSE(never.restore(hm::proto::kResetWatchdog));
  EXPECT_EQ(never.size(), 0u);
}

TEST(StripQueue, FullDropsOldestAndFreshStripsGoFirst) {
  StripQueue q;
  q.clear();
  uint16_t dropped = 0xFFFF;
  const uint8_t n = hm::app::kStripQueueLen;
  for (uint8_t i = 0; i < n; ++i) {
    ASSERT_EQ(q.push(make_strip(i, 4, hm::kStripAlongX, 0x11), &dropped), hm::Status::Ok);
  }
  // Send the oldest, then a new strip must come before the resend of the oldest.
  const QueuedStrip* first = q.due(0, 100);
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(first->seq, 0u);
  q.mark_sent(first, 0);
  const QueuedStrip* second = q.due(1000, 100);
  ASSERT_NE(second, nullptr);
  EXPECT_EQ(second->seq, 1u);  // never sent beats overdue
  // One more than capacity: seq 0 (the oldest) is dropped.
  EXPECT_EQ(q.push(make_strip(9, 4, hm::kStripAlongX, 0x22), &dropped), hm::Status::Full);
  EXPECT_EQ(dropped, 0u);
  EXPECT_EQ(q.size(), n);
  EXPECT_FALSE(q.ack(0));
  EXPECT_TRUE(q.ack(n));  // the new strip got seq n
  hm::EvictedStrip too_long = make_strip(0, 1, hm::kStripAlongX, 0);
  too_long.len = static_cast<uint8_t>(hm::app::kStripMaxCells + 1);
  EXPECT_EQ(q.push(too_long, &dropped), hm::Status::Invalid);
}

hm::Status accept_strip(void*, const hm::EvictedStrip&) {
  return hm::Status::Ok;
}

// Bridge model: world cell -> count, fed with GridDelta messages.
using WorldMap = std::map<std::pair<int, int>, int>;

void drain(hm::app::DeltaTracker& t, const hm::GridView& g, WorldMap& bridge, int* frames) {
  hm::proto::GridDelta d{};
  while (t.next_delta(g, hm::app::kDeltaBlocks, &d)) {
    ++*frames;
    ASSERT_LE(d.count, hm::app::kDeltaCells);
    for (uint8_t i = 0; i < d.count; ++i) {
      const int wx = d.origin_x_cells + d.cells[i].cell_index % hm::kGridW;
      const int wy = d.origin_y_cells + d.cells[i].cell_index / hm::kGridW;
      bridge[{wx, wy}] = d.cells[i].value;
    }
  }
}

TEST(DeltaTracker, BlockGeometry) {
  EXPECT_EQ(hm::kGridW % hm::app::kDeltaBlockW, 0);
  EXPECT_EQ(hm::kGridH % hm::app::kDeltaBlockH, 0);
  EXPECT_EQ(hm::app::kDeltaBlockW % 2, 0);
  EXPECT_LE(hm::app::kDeltaBlockW * hm::app::kDeltaBlockH, hm::app::kDeltaCells);
}

TEST(DeltaTracker, EmptyWindowSendsNothing) {
  static uint8_t cells[hm::kGridW / 2 * hm::kGridH];
  hm::GridView g(cells, hm::kGridW, hm::kGridH, -10, 4);
  hm::app::DeltaTracker t;
  hm::proto::GridDelta d{};
  EXPECT_FALSE(t.next_delta(g, hm::app::kDeltaBlocks, &d));
}

TEST(DeltaTracker, RandomEditsAndScrollsReachTheBridgeExactly) {
  static uint8_t cells[hm::kGridW / 2 * hm::kGridH];
  hm::GridView g(cells, hm::kGridW, hm::kGridH, -20, 7);
  hm::app::DeltaTracker t;
  WorldMap bridge;
  std::mt19937 rng(5);
  int frames = 0;
  for (int round = 0; round < 40; ++round) {
    for (int k = 0; k < 30; ++k) {
      const int16_t x = static_cast<int16_t>(g.origin_x() + static_cast<int>(rng() % hm::kGridW));
      const int16_t y = static_cast<int16_t>(g.origin_y() + static_cast<int>(rng() % hm::kGridH));
      ASSERT_EQ(g.set_code(x, y, static_cast<uint8_t>(1 + rng() % hm::kCodeMax)), hm::Status::Ok);
    }
    if (round % 5 == 4) {
      // Scroll a few cells; evicted cells leave the window (they would go out as strips).
      const int16_t nx = static_cast<int16_t>(g.origin_x() + static_cast<int>(rng() % 7) - 3);
      const int16_t ny = static_cast<int16_t>(g.origin_y() + static_cast<int>(rng() % 7) - 3);
      const int16_t ox = g.origin_x(), oy = g.origin_y();
      ASSERT_EQ(g.scroll_to(nx, ny, accept_strip, nullptr), hm::Status::Ok);
      t.on_scroll(g, ox, oy);
    }
    drain(t, g, bridge, &frames);
    // Reference: every observed cell of the window must be in the bridge map with its count.
    for (int y = g.origin_y(); y < g.origin_y() + hm::kGridH; ++y) {
      for (int x = g.origin_x(); x < g.origin_x() + hm::kGridW; ++x) {
        const uint8_t code = g.code_at(static_cast<int16_t>(x), static_cast<int16_t>(y));
        if (!hm::code_observed(code)) continue;
        const auto it = bridge.find({x, y});
        ASSERT_NE(it, bridge.end()) << round << " " << x << "," << y;
        EXPECT_EQ(it->second, hm::count_from_code(code)) << round << " " << x << "," << y;
      }
    }
  }
  EXPECT_GT(frames, 40);
  // Nothing changed: nothing more to send. A snapshot request resends every observed block.
  int again = 0;
  drain(t, g, bridge, &again);
  EXPECT_EQ(again, 0);
  t.invalidate_all(g);
  WorldMap fresh;
  drain(t, g, fresh, &again);
  size_t observed = 0;
  for (int y = g.origin_y(); y < g.origin_y() + hm::kGridH; ++y) {
    for (int x = g.origin_x(); x < g.origin_x() + hm::kGridW; ++x) {
      if (hm::code_observed(g.code_at(static_cast<int16_t>(x), static_cast<int16_t>(y))))
        ++observed;
    }
  }
  EXPECT_EQ(fresh.size(), observed);
}

TEST(DeltaTracker, ReenteredCellWithTheOldBytesIsStillSent) {
  static uint8_t cells[hm::kGridW / 2 * hm::kGridH];
  hm::GridView g(cells, hm::kGridW, hm::kGridH, 0, 0);
  hm::app::DeltaTracker t;
  WorldMap bridge;
  int frames = 0;
  ASSERT_EQ(g.set_code(0, 10, 5), hm::Status::Ok);
  drain(t, g, bridge, &frames);
  ASSERT_EQ(bridge.count({0, 10}), 1u);
  // Scroll one column: world column 0 leaves, column W enters in the same physical column.
  ASSERT_EQ(g.scroll_to(1, 0, accept_strip, nullptr), hm::Status::Ok);
  t.on_scroll(g, 0, 0);
  // Observing the new cell with the old code, before the next check, restores the block's old
  // bytes exactly: only on_scroll()'s forced resend reports it.
  ASSERT_EQ(g.set_code(hm::kGridW, 10, 5), hm::Status::Ok);
  drain(t, g, bridge, &frames);
  EXPECT_EQ(bridge.count({hm::kGridW, 10}), 1u);
}

}  // namespace
