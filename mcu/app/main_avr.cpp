// Firmware entry point for the AVR boards: read the reset cause, bring the board up, then run
// the app forever. Everything else lives in hm_app (hm/app/app.hpp), which host_sim runs natively.
#include <avr/io.h>

#include "hm/app/app.hpp"
#include "hm/hal/system.hpp"
#include "hm/hal/time.hpp"
#include "hm/proto/messages.hpp"

namespace hm {
/// Set by the AVR assert hook (mcu/ports/avr/assert.cpp) just before its watchdog reset; lives in
/// .noinit, so it is garbage after power-on and only meaningful after a watchdog reset.
extern uint16_t g_last_assert_id;
namespace avr {
/// MCUSR as the port's .init3 code found it, before it cleared the register and stopped the
/// watchdog (mcu/ports/avr/system.cpp): by main() MCUSR itself reads 0.
extern uint8_t g_reset_flags;
}  // namespace avr
}  // namespace hm

int main() {
  // The reset cause from the port's early copy (MCUSR itself was cleared by then).
  const uint8_t mcusr = hm::avr::g_reset_flags;

  hm::app::BootInfo boot;
  boot.reset_cause_flags = static_cast<uint8_t>(mcusr & 0x1Fu);
  boot.last_assert_id = (mcusr & (1u << WDRF)) ? hm::g_last_assert_id : 0;
  if (boot.last_assert_id != 0) {
    boot.reset_cause_flags =
        static_cast<uint8_t>(boot.reset_cause_flags | hm::proto::kResetSoftware);
  }
  hm::g_last_assert_id = 0;  // a later plain watchdog reset must not repeat this id

  hm::hal::board_init();
  hm::app::app_init(hm::hal::time_us(), boot);
  for (;;) hm::app::app_step(hm::hal::time_us());
}
