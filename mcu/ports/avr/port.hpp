// Internal interface between the files of the AVR port (not part of the HAL): per-peripheral
// init functions called by hal::board_init(), and the time stamp used inside interrupts.
#pragma once
#include <stdint.h>

namespace hm {
namespace avr {

/// Timer1 ticks (0.5 us) per period: Timer1 runs fast PWM mode 14 with TOP = 39999, i.e. 20 ms,
/// the microsecond time base and the servo frame (the Mega's servo timer uses the same TOP).
constexpr uint16_t kTimer1Top = 39999;
constexpr uint32_t kTimer1PeriodUs = 20000;

/// time_us() for callers that already run with interrupts disabled (ISRs).
uint32_t time_us_isr();

void time_init();
void sonar_init();
void encoder_init();
void motor_init();
void adc_init();

}  // namespace avr
}  // namespace hm
