/// @file
/// HAL serial link to the bridge (UART0 on AVR): interrupt-driven ring buffers, non-blocking.
#pragma once
#include <stdint.h>

namespace hm {
namespace hal {

/// (Re)starts the UART at @p baud (8N1), emptying both buffers. board_init() calls it with
/// HM_CFG_UART_BAUD. Rates the clock cannot reach within 2.5 % are set to the nearest divisor.
void uart_init(uint32_t baud);

/// Queues up to @p len bytes of @p data for sending. Returns the number accepted
/// (0..len, fewer when the tx buffer is full). Never blocks.
uint16_t uart_write(const uint8_t* data, uint16_t len);

/// Free space in the tx buffer, in bytes.
uint16_t uart_tx_free();

/// The free part of the tx buffer, for assembling a frame in place (no frame buffer of its own):
/// byte i of it is ring[(start + i) & mask], i < free_bytes. The ISR does not see those bytes
/// until uart_tx_commit(); any other tx call in between invalidates the window.
struct UartTxWindow {
  uint8_t* ring;
  uint16_t mask;        ///< ring size - 1 (a power of two minus one)
  uint16_t start;       ///< index of the first free byte, <= mask
  uint16_t free_bytes;  ///< as uart_tx_free()
};
/// Opens the tx buffer's free part for writing (see UartTxWindow). Never blocks.
UartTxWindow uart_tx_window();
/// Queues for sending the first @p len bytes written into the last uart_tx_window()
/// (@p len <= its free_bytes; 0 queues nothing).
void uart_tx_commit(uint16_t len);

/// Moves up to @p max received bytes into @p out. Returns the number moved (0 when none).
/// Never blocks.
uint16_t uart_read(uint8_t* out, uint16_t max);

/// Received bytes lost because the rx buffer was full or the UART reported an overrun/framing
/// error, since boot (saturates at 65535).
uint16_t uart_rx_errors();

}  // namespace hal
}  // namespace hm
