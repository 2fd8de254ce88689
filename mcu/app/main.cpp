// Firmware entry point (placeholder until the firmware app lands).
#include "hm/core/fixed.hpp"

int main() {
  volatile uint16_t a = 1234;
  volatile int16_t s = hm::sin_q15(a);
  (void)s;
  for (;;) {
  }
}
