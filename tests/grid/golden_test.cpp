// Golden trace: tests/golden/grid_trace.bin replayed through the mapping core must give the hash
// committed in tests/golden/grid_trace.hash (tools/regen-golden.sh regenerates both; with
// HM_GOLDEN_WRITE=1 this test writes the hash file instead of comparing). The same trace runs on
// the ATmega2560 in simavr (mcu/bench, CTest hm_grid_avr_bench) and must give the same hash.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "hm/core/grid_trace.hpp"

namespace {

const std::string kDir = std::string(HM_SOURCE_DIR) + "/tests/golden/";

std::vector<uint8_t> load_trace() {
  std::ifstream f(kDir + "grid_trace.bin", std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

TEST(GridGolden, TraceReplaysToTheCommittedHash) {
  const auto trace = load_trace();
  ASSERT_GT(trace.size(), 1000u) << "missing " << kDir << "grid_trace.bin (tools/regen-golden.sh)";
  hm::Grid<96, 96> grid;
  hm::TraceReplay replay(grid.view());
  ASSERT_EQ(replay.feed(trace.data(), trace.size()), hm::Status::Ok);
  const uint32_t hash = replay.finish();
  // The trace exercises every path: hits, no-echo clears, all three rejections, scrolling.
  EXPECT_GT(replay.stats().hits, 1000);
  EXPECT_GT(replay.stats().no_echo, 10);
  EXPECT_GT(replay.stats().below_min, 0);
  EXPECT_GT(replay.stats().above_max, 0);
  EXPECT_GT(replay.stats().invalid, 0);
  EXPECT_GT(replay.strips(), 100);
  char hex[16];
  std::snprintf(hex, sizeof hex, "%08x", hash);
  std::printf("golden grid trace: %zu bytes, hash %s, %u strips\n", trace.size(), hex,
              replay.strips());
  if (std::getenv("HM_GOLDEN_WRITE") != nullptr) {
    std::ofstream(kDir + "grid_trace.hash") << hex << "\n";
    GTEST_SKIP() << "wrote " << kDir << "grid_trace.hash";
  }
  std::ifstream f(kDir + "grid_trace.hash");
  std::string want;
  f >> want;
  EXPECT_EQ(want, hex) << "grid output changed: explain it and run tools/regen-golden.sh";
}

TEST(GridGolden, ChunkedFeedEqualsWholeAndBadTracesFail) {
  const auto trace = load_trace();
  ASSERT_GT(trace.size(), 1000u);
  hm::Grid<96, 96> a, b;
  const uint32_t whole = hm::replay_trace(a.view(), trace.data(), trace.size());
  hm::TraceReplay r(b.view());
  for (size_t off = 0; off < trace.size(); off += 7)
    r.feed(trace.data() + off, std::min<size_t>(7, trace.size() - off));
  EXPECT_EQ(r.finish(), whole);
  EXPECT_NE(whole, 0u);
  hm::Grid<96, 96> c;
  EXPECT_EQ(hm::replay_trace(c.view(), trace.data(), trace.size() - 3), 0u) << "truncated record";
  std::vector<uint8_t> bad(trace);
  bad[6] = 'Z';
  hm::Grid<96, 96> d;
  EXPECT_EQ(hm::replay_trace(d.view(), bad.data(), bad.size()), 0u) << "unknown record";
  hm::Grid<64, 64> e;
  EXPECT_EQ(hm::replay_trace(e.view(), trace.data(), trace.size()), 0u) << "window size mismatch";
}

}  // namespace
