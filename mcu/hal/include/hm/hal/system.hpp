/// @file
/// HAL board bring-up, watchdog and stack measurement.
#pragma once
#include <stdint.h>

namespace hm {
namespace hal {

/// Configures every peripheral the HAL uses (time base, sonar pins and edge capture, encoders,
/// motors off, servo centred, ADC, UART at HM_CFG_UART_BAUD) and enables interrupts.
/// Call once, first thing in main().
void board_init();

/// Starts the watchdog with the shortest hardware timeout >= @p timeout_ms (AVR: 15 ms .. 8 s;
/// longer requests get the longest). Once enabled it cannot be disabled.
void watchdog_enable(uint16_t timeout_ms);

/// Restarts the watchdog timeout.
void watchdog_feed();

/// Bytes between the end of static RAM and the deepest stack use seen so far (the port paints
/// free RAM at startup and scans for the first overwritten byte). 0 means the stack reached
/// static data.
uint16_t stack_free_bytes();

}  // namespace hal
}  // namespace hm
