// Priority arbitration (see arbiter.hpp).
// HM_ASSERT ids of this module: 0x0A01 table full / null name, 0x0A02 duplicate priority,
// 0x0A03 unknown process index.
#include "hm/core/arbiter.hpp"

namespace hm {

uint8_t prioritize(const Process* procs, uint8_t count, MotorCmd* out) {
  uint8_t best = kNoProcess;
  for (uint8_t i = 0; i < count; ++i) {
    if (procs[i].enabled && (best == kNoProcess || procs[i].priority > procs[best].priority))
      best = i;
  }
  *out = best == kNoProcess ? MotorCmd{0, 0} : procs[best].output;
  return best;
}

}  // namespace hm
