// AVR time base on Timer1: clk/8 = 0.5 us ticks, fast PWM mode 14 with TOP 39999 (20 ms
// periods; on the Uno also the servo frame on OC1A). The overflow interrupt adds 20 ms; readers add
// the counter and correct for an overflow that is pending but not yet serviced.
#include <avr/interrupt.h>
#include <avr/io.h>

#include "hm/hal/time.hpp"
#include "port.hpp"

namespace hm {
namespace avr {
namespace {
volatile uint32_t g_base_us = 0;
volatile uint32_t g_base_ms = 0;

// Base values and counter with the pending-overflow correction; interrupts must be off.
inline void snapshot(uint32_t* base_us, uint32_t* base_ms, uint16_t* ticks) {
  uint32_t us = g_base_us;
  uint32_t ms = g_base_ms;
  uint16_t t = TCNT1;
  if ((TIFR1 & _BV(TOV1)) != 0) {
    t = TCNT1;  // re-read: the overflow happened before or after the first read
    us += kTimer1PeriodUs;
    ms += kTimer1PeriodUs / 1000u;
  }
  *base_us = us;
  *base_ms = ms;
  *ticks = t;
}
}  // namespace

void time_init() {
  // TOP first, clock last (simulators, like the hardware's double buffering, see TOP at start).
  TCCR1B = 0;
  ICR1 = kTimer1Top;
  TCNT1 = 0;
  TCCR1A = _BV(WGM11);                           // mode 14: fast PWM, TOP = ICR1
  TCCR1B = _BV(WGM13) | _BV(WGM12) | _BV(CS11);  // clk/8
  TIFR1 = _BV(TOV1);
  TIMSK1 = _BV(TOIE1);
}

uint32_t time_us_isr() {
  uint32_t us, ms;
  uint16_t t;
  snapshot(&us, &ms, &t);
  return us + (t >> 1);
}

}  // namespace avr

namespace hal {

uint32_t time_us() {
  const uint8_t sreg = SREG;
  cli();
  const uint32_t t = avr::time_us_isr();
  SREG = sreg;
  return t;
}

uint32_t time_ms() {
  const uint8_t sreg = SREG;
  cli();
  uint32_t us, ms;
  uint16_t t;
  avr::snapshot(&us, &ms, &t);
  SREG = sreg;
  return ms + t / 2000u;
}

}  // namespace hal
}  // namespace hm

ISR(TIMER1_OVF_vect) {
  hm::avr::g_base_us += hm::avr::kTimer1PeriodUs;
  hm::avr::g_base_ms += hm::avr::kTimer1PeriodUs / 1000u;
}
