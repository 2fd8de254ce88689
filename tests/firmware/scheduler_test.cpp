// Cooperative scheduler: task rates against a slot-counting reference, late-start and tick-budget
// overrun counting, watchdog feeding, and clock wrap.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "hm/core/scheduler.hpp"

namespace {

struct Log {
  std::vector<uint32_t> times;
};
void record(void* ctx, uint32_t now_ms) {
  static_cast<Log*>(ctx)->times.push_back(now_ms);
}
void count_feed(void* ctx) {
  ++*static_cast<int*>(ctx);
}

// Reference: a task of period p first due at d, ticked at the times in `ticks`, runs once at the
// first tick inside each slot [d + k p, d + (k+1) p) that contains a tick, provided no overrun
// happens (every slot contains a tick).
std::vector<uint32_t> reference_runs(const std::vector<uint32_t>& ticks, uint32_t d, uint32_t p) {
  std::vector<uint32_t> out;
  uint32_t due = d;
  for (uint32_t t : ticks) {
    if (t >= due) {
      out.push_back(t);
      due += p;
    }
  }
  return out;
}

TEST(Scheduler, RatesMatchReferenceWhenTicksAreDenserThanPeriods) {
  for (uint32_t tick_ms : {1u, 3u, 7u, 9u}) {
    hm::Scheduler<4> s;
    Log a, b, c;
    s.add("a", record, &a, 10, 0);
    s.add("b", record, &b, 20, 5);
    s.add("c", record, &c, 50, 2);
    std::vector<uint32_t> ticks;
    for (uint32_t t = 0; t < 1000; t += tick_ms) {
      ticks.push_back(t);
      s.run(t);
      s.end_tick(t);
    }
    EXPECT_EQ(a.times, reference_runs(ticks, 0, 10)) << tick_ms;
    EXPECT_EQ(b.times, reference_runs(ticks, 5, 20)) << tick_ms;
    EXPECT_EQ(c.times, reference_runs(ticks, 2, 50)) << tick_ms;
    // Long-run rate: one run per slot.
    EXPECT_EQ(a.times.size(), 100u) << tick_ms;
    EXPECT_EQ(s.total_overruns(), 0u) << tick_ms;
    EXPECT_EQ(s.task(0).runs, a.times.size());
  }
}

TEST(Scheduler, LateStartCountsOverrunAndRephases) {
  hm::Scheduler<2> s;
  Log a;
  s.add("a", record, &a, 10, 0);
  s.run(0);   // on time, next due 10
  s.run(19);  // 9 ms late: fine, next due 20
  EXPECT_EQ(s.task(0).overruns, 0u);
  EXPECT_EQ(s.task(0).due_ms, 20u);
  s.run(30);  // 10 ms late = a full period: overrun, next due 40
  EXPECT_EQ(s.task(0).overruns, 1u);
  EXPECT_EQ(s.task(0).due_ms, 40u);
  s.run(95);  // 55 ms late: one overrun (not a burst of catch-up runs), next due 105
  EXPECT_EQ(s.task(0).overruns, 2u);
  EXPECT_EQ(s.task(0).due_ms, 105u);
  s.run(100);
  EXPECT_EQ(a.times, (std::vector<uint32_t>{0, 19, 30, 95}));
  EXPECT_EQ(s.total_overruns(), 2u);
}

TEST(Scheduler, TickBudgetOverrunAndWatchdogFeed) {
  int feeds = 0;
  hm::Scheduler<1> s(5, count_feed, &feeds);
  Log a;
  s.add("a", record, &a, 10, 100);
  s.run(100);
  s.end_tick(105);  // exactly the budget: fine
  EXPECT_EQ(s.tick_overruns(), 0u);
  s.run(106);
  s.end_tick(112);  // 6 ms > 5
  EXPECT_EQ(s.tick_overruns(), 1u);
  EXPECT_EQ(s.longest_tick_ms(), 6u);
  EXPECT_EQ(feeds, 2);
  EXPECT_EQ(s.total_overruns(), 1u);
}

TEST(Scheduler, ResetInPlaceIsANewScheduler) {
  int feeds = 0, other_feeds = 0;
  hm::Scheduler<2> s(5, count_feed, &feeds);
  Log a;
  s.add("a", record, &a, 10, 0);
  s.run(0);
  s.end_tick(20);  // a tick overrun, the longest tick
  s.run(100);      // a late start
  s.end_tick(100);
  ASSERT_NE(s.total_overruns(), 0u);
  s.reset(3, count_feed, &other_feeds);
  EXPECT_EQ(s.count(), 0u);
  EXPECT_EQ(s.tick_overruns(), 0u);
  EXPECT_EQ(s.total_overruns(), 0u);
  EXPECT_EQ(s.longest_tick_ms(), 0u);
  Log b;
  EXPECT_EQ(s.add("b", record, &b, 7, 50), 0u);
  EXPECT_EQ(s.task(0).runs, 0u);
  s.run(50);
  s.end_tick(54);  // 4 ms > the new budget of 3
  EXPECT_EQ(b.times, std::vector<uint32_t>{50});
  EXPECT_EQ(s.tick_overruns(), 1u);
  EXPECT_EQ(other_feeds, 1);
  EXPECT_EQ(feeds, 2);  // the old feed is not called after the reset
}

TEST(Scheduler, NoBudgetNoFeedIsAllowed) {
  hm::Scheduler<1> s;
  Log a;
  s.add("a", record, &a, 3, 0);
  s.run(0);
  s.end_tick(1000);
  EXPECT_EQ(s.tick_overruns(), 0u);
  EXPECT_EQ(s.longest_tick_ms(), 1000u);
}

TEST(Scheduler, WrapAroundKeepsRate) {
  hm::Scheduler<1> s;
  Log a;
  const uint32_t t0 = 0xFFFFFFF0u;
  s.add("a", record, &a, 10, t0);
  for (uint32_t k = 0; k < 100; ++k) s.run(t0 + k);  // crosses 2^32
  ASSERT_EQ(a.times.size(), 10u);
  for (size_t i = 0; i < a.times.size(); ++i)
    EXPECT_EQ(a.times[i], static_cast<uint32_t>(t0 + 10 * i));
  EXPECT_EQ(s.total_overruns(), 0u);
}

TEST(Scheduler, TaskOrderIsTableOrderAndReturnCount) {
  std::vector<int> order;
  struct Ctx {
    std::vector<int>* order;
    int id;
  };
  Ctx c1{&order, 1}, c2{&order, 2};
  auto fn = [](void* ctx, uint32_t) {
    auto* c = static_cast<Ctx*>(ctx);
    c->order->push_back(c->id);
  };
  hm::Scheduler<2> s;
  s.add("one", fn, &c1, 10, 0);
  s.add("two", fn, &c2, 10, 0);
  EXPECT_EQ(s.run(0), 2u);
  EXPECT_EQ(s.run(5), 0u);
  EXPECT_EQ(order, (std::vector<int>{1, 2}));
}

TEST(SchedulerDeath, ZeroPeriodAsserts) {
  hm::Scheduler<1> s;
  EXPECT_DEATH(s.add("z", record, nullptr, 0, 0), "HM_ASSERT failed: id 2592");  // 0x0A20
}

}  // namespace
