// AVR board bring-up, watchdog and stack painting. Free RAM between the end of static data
// (_end) and the top of RAM (__stack) is filled with kPaint before main() (.init1, before the
// stack exists); stack_free_bytes() counts the untouched bytes from the bottom up.
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/wdt.h>

#include "hm/core/config.hpp"
#include "hm/hal/system.hpp"
#include "hm/hal/uart.hpp"
#include "pins.hpp"
#include "port.hpp"

extern "C" {
extern uint8_t _end;
extern uint8_t __stack;
}

namespace hm {
namespace avr {

/// MCUSR at reset (power-on, external, brown-out, watchdog bits); read by the app if it wants.
uint8_t g_reset_flags __attribute__((section(".noinit")));

}  // namespace avr
}  // namespace hm

// Runs before the C runtime sets up the stack: plain assembly, registers only.
extern "C" void hm_paint_stack() __attribute__((naked, used, section(".init1")));
extern "C" void hm_paint_stack() {
  __asm__ __volatile__(
      "    ldi r30, lo8(_end)\n"
      "    ldi r31, hi8(_end)\n"
      "    ldi r24, 0xc5\n"
      "    ldi r25, hi8(__stack)\n"
      "    rjmp 2f\n"
      "1:  st Z+, r24\n"
      "2:  cpi r30, lo8(__stack)\n"
      "    cpc r31, r25\n"
      "    brlo 1b\n"
      "    breq 1b\n" ::);
}

// After a watchdog reset the watchdog stays on (15 ms): stop it before the C runtime can stall.
extern "C" void hm_early_wdt_off() __attribute__((naked, used, section(".init3")));
extern "C" void hm_early_wdt_off() {
  hm::avr::g_reset_flags = MCUSR;
  MCUSR = 0;
  wdt_disable();
}

namespace hm {
namespace hal {

void board_init() {
  cli();
  avr::time_init();
  avr::motor_init();  // after time_init: the servo shares Timer1
  avr::sonar_init();
  avr::encoder_init();
  avr::adc_init();
  uart_init(HM_CFG_UART_BAUD);
  sei();
}

void watchdog_enable(uint16_t timeout_ms) {
  // WDTO_* values 0..9 are 16 ms * 2^n (15 ms .. 8 s).
  uint8_t code = 0;
  uint16_t period_ms = 16;
  while (code < 9 && period_ms < timeout_ms) {
    ++code;
    period_ms = static_cast<uint16_t>(period_ms * 2u);
  }
  wdt_enable(code);
}

void watchdog_feed() {
  wdt_reset();
}

// Cost: about 6 cycles (0.4 us) per untouched byte, e.g. 3 ms for 7.5 KB free on the Mega.
uint16_t stack_free_bytes() {
  const uint8_t* p = &_end;
  const uint8_t* const top = &__stack;
  uint16_t n = 0;
  while (p <= top && *p == 0xc5) {
    ++p;
    ++n;
  }
  return n;
}

}  // namespace hal
}  // namespace hm
