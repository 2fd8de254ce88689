/// @file
/// HAL critical sections: interrupts off, nestable by saving the previous state.
#pragma once
#include <stdint.h>

namespace hm {
namespace hal {

/// Disables interrupts and returns the previous interrupt state for critical_exit().
uint8_t critical_enter();

/// Restores the interrupt state @p saved returned by the matching critical_enter().
void critical_exit(uint8_t saved);

/// Scoped critical section: interrupts off for the lifetime of the object.
struct CriticalSection {
  CriticalSection() : saved_(critical_enter()) {}
  ~CriticalSection() { critical_exit(saved_); }
  CriticalSection(const CriticalSection&) = delete;
  CriticalSection& operator=(const CriticalSection&) = delete;

 private:
  uint8_t saved_;
};

}  // namespace hal
}  // namespace hm
