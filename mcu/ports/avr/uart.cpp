// AVR UART0: 8N1, double speed (U2X), interrupt-driven rx and tx rings of HM_CFG_UART_RX_BYTES /
// HM_CFG_UART_TX_BYTES (powers of two up to 256, so 8-bit indices wrap by masking).
#include <avr/interrupt.h>
#include <avr/io.h>

#include "hm/core/config.hpp"
#include "hm/hal/uart.hpp"
#include "pins.hpp"
#include "port.hpp"

static_assert((HM_CFG_UART_RX_BYTES & (HM_CFG_UART_RX_BYTES - 1)) == 0 &&
                  HM_CFG_UART_RX_BYTES <= 256,
              "rx size");
static_assert((HM_CFG_UART_TX_BYTES & (HM_CFG_UART_TX_BYTES - 1)) == 0 &&
                  HM_CFG_UART_TX_BYTES <= 256,
              "tx size");

namespace hm {
namespace avr {
namespace {
constexpr uint8_t kRxMask = HM_CFG_UART_RX_BYTES - 1;
constexpr uint8_t kTxMask = HM_CFG_UART_TX_BYTES - 1;
uint8_t g_rx[HM_CFG_UART_RX_BYTES];
uint8_t g_tx[HM_CFG_UART_TX_BYTES];
// Free-running 16-bit positions; count = write - read.
volatile uint16_t g_rx_write = 0, g_rx_read = 0;
volatile uint16_t g_tx_write = 0, g_tx_read = 0;
volatile uint16_t g_rx_errors = 0;

void bump_errors() {
  if (g_rx_errors != 0xFFFFu) g_rx_errors = static_cast<uint16_t>(g_rx_errors + 1u);
}
}  // namespace
}  // namespace avr

namespace hal {

void uart_init(uint32_t baud) {
  const uint8_t sreg = SREG;
  cli();
  const uint32_t div = (F_CPU + 4u * baud) / (8u * baud);  // U2X: baud = F_CPU / (8 (UBRR + 1))
  const uint16_t ubrr = static_cast<uint16_t>(div == 0 ? 0 : (div > 4096u ? 4095u : div - 1u));
  UCSR0B = 0;
  UBRR0 = ubrr;
  UCSR0A = _BV(U2X0);
  UCSR0C = static_cast<uint8_t>(_BV(UCSZ01) | _BV(UCSZ00));
  avr::g_rx_write = avr::g_rx_read = 0;
  avr::g_tx_write = avr::g_tx_read = 0;
  UCSR0B = static_cast<uint8_t>(_BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0));
  SREG = sreg;
}

uint16_t uart_tx_free() {
  const uint8_t sreg = SREG;
  cli();
  const uint16_t used = static_cast<uint16_t>(avr::g_tx_write - avr::g_tx_read);
  SREG = sreg;
  return static_cast<uint16_t>(HM_CFG_UART_TX_BYTES - used);
}

UartTxWindow uart_tx_window() {
  // Only the writer side moves g_tx_write, so start stays valid while the ISR drains the ring.
  return UartTxWindow{avr::g_tx, avr::kTxMask,
                      static_cast<uint16_t>(static_cast<uint8_t>(avr::g_tx_write) & avr::kTxMask),
                      uart_tx_free()};
}

void uart_tx_commit(uint16_t len) {
  if (len == 0) return;
  const uint8_t sreg = SREG;
  cli();
  avr::g_tx_write = static_cast<uint16_t>(avr::g_tx_write + len);
  UCSR0B = static_cast<uint8_t>(UCSR0B | _BV(UDRIE0));
  SREG = sreg;
}

uint16_t uart_write(const uint8_t* data, uint16_t len) {
  const UartTxWindow w = uart_tx_window();
  const uint16_t n = len < w.free_bytes ? len : w.free_bytes;
  for (uint16_t i = 0; i < n; ++i) w.ring[(w.start + i) & w.mask] = data[i];
  uart_tx_commit(n);
  return n;
}

uint16_t uart_read(uint8_t* out, uint16_t max) {
  const uint8_t sreg = SREG;
  cli();
  const uint16_t avail = static_cast<uint16_t>(avr::g_rx_write - avr::g_rx_read);
  SREG = sreg;
  const uint16_t n = avail < max ? avail : max;
  uint16_t r = avr::g_rx_read;  // only this function writes g_rx_read
  for (uint16_t i = 0; i < n; ++i) {
    out[i] = avr::g_rx[static_cast<uint8_t>(r) & avr::kRxMask];
    r = static_cast<uint16_t>(r + 1u);
  }
  cli();
  avr::g_rx_read = r;
  SREG = sreg;
  return n;
}

uint16_t uart_rx_errors() {
  const uint8_t sreg = SREG;
  cli();
  const uint16_t e = avr::g_rx_errors;
  SREG = sreg;
  return e;
}

}  // namespace hal
}  // namespace hm

ISR(HM_UART_RX_VECT) {
  using namespace hm::avr;
  const uint8_t status = UCSR0A;
  const uint8_t byte = UDR0;
  if ((status & (_BV(FE0) | _BV(DOR0))) != 0) bump_errors();
  if (static_cast<uint16_t>(g_rx_write - g_rx_read) >= HM_CFG_UART_RX_BYTES) {
    bump_errors();
    return;
  }
  g_rx[static_cast<uint8_t>(g_rx_write) & kRxMask] = byte;
  g_rx_write = static_cast<uint16_t>(g_rx_write + 1u);
}

ISR(HM_UART_UDRE_VECT) {
  using namespace hm::avr;
  if (g_tx_read == g_tx_write) {
    UCSR0B = static_cast<uint8_t>(UCSR0B & ~_BV(UDRIE0));
    return;
  }
  UDR0 = g_tx[static_cast<uint8_t>(g_tx_read) & kTxMask];
  g_tx_read = static_cast<uint16_t>(g_tx_read + 1u);
}
