// AVR critical sections: save SREG (with its I flag), disable interrupts, restore.
#include <avr/interrupt.h>
#include <avr/io.h>

#include "hm/hal/critical.hpp"

namespace hm {
namespace hal {

uint8_t critical_enter() {
  const uint8_t sreg = SREG;
  cli();  // includes a compiler memory barrier
  return sreg;
}

void critical_exit(uint8_t saved) {
  __asm__ __volatile__("" ::: "memory");
  SREG = saved;
}

}  // namespace hal
}  // namespace hm
