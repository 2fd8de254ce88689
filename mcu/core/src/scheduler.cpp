// Cooperative scheduler (see scheduler.hpp).
// HM_ASSERT ids of this module: 0x0A20 bad task registration / table full, 0x0A21 unknown task.
#include "hm/core/scheduler.hpp"

namespace hm {
namespace {

uint16_t bump(uint16_t v) {
  return v == 0xFFFFu ? v : static_cast<uint16_t>(v + 1u);
}

}  // namespace

uint8_t scheduler_run(Task* tasks, uint8_t count, uint32_t now_ms) {
  uint8_t ran = 0;
  for (uint8_t i = 0; i < count; ++i) {
    Task& t = tasks[i];
    const uint32_t late_ms = now_ms - t.due_ms;
    if (late_ms >= 0x80000000u) continue;  // due time still in the future (wrap-safe)
    if (late_ms >= t.period_ms) {
      t.overruns = bump(t.overruns);
      t.due_ms = now_ms + t.period_ms;  // missed a slot: re-phase instead of running a burst
    } else {
      t.due_ms += t.period_ms;
    }
    t.runs = bump(t.runs);
    t.fn(t.ctx, now_ms);
    ++ran;
  }
  return ran;
}

}  // namespace hm

// Rationale
// - "Late by a full period" is the overrun criterion because a task that is late by less still
//   runs once per slot on average; one that is a period late has lost a slot for good.
// - Re-phasing after an overrun (due = now + period) avoids a catch-up burst that would make the
//   next tick overrun too; in the normal case due += period keeps the long-run rate exact.
// - Differences of uint32_t times are taken modulo 2^32 and read as "in the past" when below
//   2^31, which stays correct across the counter wrap as long as tasks run at least every 24 days.
