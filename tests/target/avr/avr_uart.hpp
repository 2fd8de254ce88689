/// @file
/// Polled USART0 output for the simavr test images (tests/target/README.md): simavr's UART model
/// prints what the program writes to UDR0, and a sleep with interrupts off ends the simulation.
#pragma once
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <stddef.h>

namespace hm_avr_test {

/// Enables the USART0 transmitter at 115200 baud (16 MHz, U2X).
inline void uart_init() {
  UCSR0A = _BV(U2X0);
  UBRR0 = 16;
  UCSR0B = _BV(TXEN0);
  UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
}

/// Sends @p n bytes, waiting for the data register before each.
inline void uart_write(const char* text, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    while (!(UCSR0A & _BV(UDRE0))) {
    }
    UDR0 = static_cast<uint8_t>(text[i]);
  }
}

/// Waits for the last byte to leave, then sleeps with interrupts off: simavr stops there.
[[noreturn]] inline void stop() {
  while (!(UCSR0A & _BV(TXC0))) {
  }
  cli();
  SMCR = _BV(SE);  // idle mode, sleep enabled (avr-libc's set_sleep_mode trips -Wconversion)
  for (;;) sleep_cpu();
}

}  // namespace hm_avr_test
