// AVR binding of the firmware's assert hook: record the id where it survives a reset (.noinit),
// then let the watchdog reset the board.
#include "hm/core/assert.hpp"

#include <avr/interrupt.h>
#include <avr/wdt.h>

namespace hm {

/// Id of the last failed HM_ASSERT; survives the watchdog reset and is reported after boot.
uint16_t g_last_assert_id __attribute__((section(".noinit")));

[[noreturn]] void assert_failed(uint16_t id) {
  cli();
  g_last_assert_id = id;
  wdt_enable(WDTO_15MS);
  for (;;) {
  }
}

}  // namespace hm
