/// @file
/// One hook for programming errors. Expected conditions (no echo, bad CRC, full queue) return a
/// Status instead; HM_ASSERT is only for states that mean the code is wrong.
///
/// The hook is bound at link time: on AVR it records the id and lets the watchdog reset the
/// board (mcu/ports/avr), in host_sim and tests it prints the id and aborts (host_sim/hal).
#pragma once
#include <stdint.h>

namespace hm {

/// Called when an HM_ASSERT fails. @p id names the check (see the table in each caller's file).
/// Never returns.
[[noreturn]] void assert_failed(uint16_t id);

}  // namespace hm

/// HM_ASSERT(id, cond): calls hm::assert_failed(id) when @p cond is false.
#define HM_ASSERT(id, cond)                                      \
  do {                                                           \
    if (!(cond)) ::hm::assert_failed(static_cast<uint16_t>(id)); \
  } while (0)
