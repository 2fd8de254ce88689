/// @file
/// ATmega2560 binding of the trace replay for simavr: output on USART0, then stop.
#include "avr_uart.hpp"
#include "hm/core/assert.hpp"
#include "trace_replay.hpp"

void hm_target_write(const char* text, size_t n) {
  hm_avr_test::uart_write(text, n);
}

namespace hm {
[[noreturn]] void assert_failed(uint16_t id) {
  char line[] = "HM-TRACE assert 0x0000\n";
  for (uint8_t i = 0; i < 4; ++i) {
    const uint8_t nibble = static_cast<uint8_t>((id >> (12u - 4u * i)) & 0xFu);
    line[18 + i] = static_cast<char>(nibble < 10 ? '0' + nibble : 'a' + nibble - 10);
  }
  hm_avr_test::uart_write(line, sizeof(line) - 1);
  hm_avr_test::stop();
}
}  // namespace hm

int main() {
  hm_avr_test::uart_init();
  hm_trace_replay_main();
  hm_avr_test::stop();
}
