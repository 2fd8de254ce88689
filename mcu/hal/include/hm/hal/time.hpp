/// @file
/// HAL time base. The core never calls these (time is an argument there); the app reads them once
/// per loop and passes the values down.
#pragma once
#include <stdint.h>

namespace hm {
namespace hal {

/// Microseconds since hal::board_init(), 1 us resolution, wrapping modulo 2^32 (about 71.6 min).
/// Compare instants by unsigned difference: `uint32_t(now_us - then_us) >= period_us`.
/// Safe to call from an ISR and with interrupts disabled.
uint32_t time_us();

/// Milliseconds since hal::board_init(), wrapping modulo 2^32 (49.7 days); the scheduler tick.
/// Consistent with time_us() to within 1 ms. Safe to call from an ISR.
uint32_t time_ms();

}  // namespace hal
}  // namespace hm
