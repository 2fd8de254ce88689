/// @file
/// Cooperative fixed-rate scheduler for the lab's "parallel" tasks (sensor updates, pose, grid,
/// behaviours, arbitration, link). No clock is read here: the caller passes the time in.
///
/// A tick is `run(now_ms)` followed by `end_tick(end_ms)`:
/// - run() executes, in table order, every task whose due time has come. A task that starts a
///   full period or more after its due time counts an overrun (it missed at least one slot) and is
///   re-phased to now + period; otherwise its next due time advances by exactly one period, so
///   rates do not drift.
/// - end_tick() compares the tick's duration (end_ms - now_ms of the matching run()) with the tick
///   budget and counts a budget overrun, then feeds the watchdog through the callback the app
///   supplied (the core never touches the hardware itself).
/// Times are uint32_t milliseconds and may wrap; all comparisons use wrap-safe differences.
#pragma once
#include <stdint.h>
#include <string.h>

#include "hm/core/assert.hpp"

namespace hm {

/// A task body: @p ctx as registered, @p now_ms the tick's time.
using TaskFn = void (*)(void* ctx, uint32_t now_ms);
/// Watchdog feed (or any end-of-tick hook), called by end_tick() with the registered context.
using FeedFn = void (*)(void* ctx);

/// One periodic task.
struct Task {
  const char* name;    ///< short name for status output, HM_FLASH (e.g. HM_FLASH_STR("sense"))
  TaskFn fn;           ///< body; never null
  void* ctx;           ///< passed to fn
  uint16_t period_ms;  ///< run every period_ms (>= 1)
  uint32_t due_ms;     ///< next due time
  uint16_t runs;       ///< times run (saturating)
  uint16_t overruns;   ///< times started a period or more late (saturating)
};

/// Runs the due tasks of @p tasks[0..count) at @p now_ms (see the file comment); returns how many
/// ran. A null @p tasks is allowed only with count 0.
uint8_t scheduler_run(Task* tasks, uint8_t count, uint32_t now_ms);

/// Fixed-capacity scheduler for at most N tasks.
template <uint8_t N>
class Scheduler {
  static_assert(N > 0, "Scheduler needs room for a task");

 public:
  /// @p budget_ms: longest acceptable tick (0 = no budget check). @p feed / @p feed_ctx: called at
  /// the end of every tick (may be null: no watchdog).
  explicit Scheduler(uint16_t budget_ms = 0, FeedFn feed = nullptr, void* feed_ctx = nullptr)
      : budget_ms_(budget_ms), feed_(feed), feed_ctx_(feed_ctx) {}

  /// Empties the table and restarts every statistic in place, with a new @p budget_ms, @p feed and
  /// @p feed_ctx: the same state as a newly constructed Scheduler, without an N-task temporary on
  /// the stack.
  void reset(uint16_t budget_ms, FeedFn feed, void* feed_ctx) {
    memset(tasks_, 0, sizeof(tasks_));
    count_ = 0;
    budget_ms_ = budget_ms;
    feed_ = feed;
    feed_ctx_ = feed_ctx;
    tick_start_ms_ = 0;
    tick_overruns_ = 0;
    longest_tick_ms_ = 0;
  }

  /// Adds task @p name running @p fn(@p ctx, now) every @p period_ms (1..65535), first at
  /// @p first_due_ms (use distinct offsets to spread tasks over ticks). Returns its index.
  /// A full table, null fn/name or a zero period are programming errors (HM_ASSERT 0x0A20).
  uint8_t add(const char* name, TaskFn fn, void* ctx, uint16_t period_ms, uint32_t first_due_ms) {
    HM_ASSERT(0x0A20, count_ < N && fn != nullptr && name != nullptr && period_ms > 0);
    tasks_[count_] = Task{name, fn, ctx, period_ms, first_due_ms, 0, 0};
    return count_++;
  }
  /// Starts a tick at @p now_ms: runs due tasks, returns how many ran.
  uint8_t run(uint32_t now_ms) {
    tick_start_ms_ = now_ms;
    return scheduler_run(tasks_, count_, now_ms);
  }
  /// Ends the tick started by the last run(): @p end_ms is the time after the tasks. Counts a tick
  /// overrun when end_ms - start > budget (budget != 0), then calls the feed callback.
  void end_tick(uint32_t end_ms) {
    const uint32_t took_ms = end_ms - tick_start_ms_;
    if (budget_ms_ != 0 && took_ms > budget_ms_) {
      if (tick_overruns_ != 0xFFFFu) ++tick_overruns_;
    }
    if (took_ms > longest_tick_ms_)
      longest_tick_ms_ = took_ms > 0xFFFFu ? 0xFFFFu : static_cast<uint16_t>(took_ms);
    if (feed_ != nullptr) feed_(feed_ctx_);
  }
  /// Task @p id (from add()); HM_ASSERT 0x0A21 if unknown.
  const Task& task(uint8_t id) const {
    HM_ASSERT(0x0A21, id < count_);
    return tasks_[id];
  }
  /// Number of tasks added.
  uint8_t count() const { return count_; }
  /// Ticks whose duration exceeded the budget (saturating).
  uint16_t tick_overruns() const { return tick_overruns_; }
  /// Sum of all tasks' late-start overruns and the tick overruns (saturating at 65535).
  uint16_t total_overruns() const {
    uint32_t sum = tick_overruns_;
    for (uint8_t i = 0; i < count_; ++i) sum += tasks_[i].overruns;
    return sum > 0xFFFFu ? 0xFFFFu : static_cast<uint16_t>(sum);
  }
  /// Longest tick seen so far, ms (saturating).
  uint16_t longest_tick_ms() const { return longest_tick_ms_; }

 private:
  Task tasks_[N] = {};
  uint8_t count_ = 0;
  uint16_t budget_ms_;
  FeedFn feed_;
  void* feed_ctx_;
  uint32_t tick_start_ms_ = 0;
  uint16_t tick_overruns_ = 0;
  uint16_t longest_tick_ms_ = 0;
};

}  // namespace hm
