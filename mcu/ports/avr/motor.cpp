// AVR drive motors (8-bit fast PWM at clk/8 = 7.8 kHz plus one direction pin per side; Timer4 on
// the Mega, Timer0 on the Uno) and the sweep servo: 20 ms frames of 0.5 us ticks, 1500 us centre
// = 3000 ticks, +-90 deg = +-1000 ticks; on the Mega Timer5 OC5A (mode 14, TOP = ICR5), on the
// Uno OC1A of the time-base Timer1 (already mode 14 with a 20 ms period).
#include <avr/interrupt.h>
#include <avr/io.h>

#include "hm/hal/motor.hpp"
#include "pins.hpp"
#include "port.hpp"

namespace hm {
namespace avr {
namespace {
constexpr uint16_t kServoCentreTicks = 3000;

uint8_t magnitude(int16_t duty) {
  const int16_t m = duty < 0 ? static_cast<int16_t>(-duty) : duty;
  return static_cast<uint8_t>(m > hal::kMotorDutyMax ? hal::kMotorDutyMax : m);
}

#if HM_MOTOR_TIMER4
#define HM_PWM_TCCRA TCCR4A
#define HM_PWM_OCR_LEFT OCR4A
#define HM_PWM_OCR_RIGHT OCR4B
constexpr uint8_t kComLeft = _BV(COM4A1);
constexpr uint8_t kComRight = _BV(COM4B1);
constexpr uint8_t kWgmA = _BV(WGM40);  // mode 5: fast PWM 8-bit (WGM40 + WGM42)
#else
#define HM_PWM_TCCRA TCCR0A
#define HM_PWM_OCR_LEFT OCR0A
#define HM_PWM_OCR_RIGHT OCR0B
constexpr uint8_t kComLeft = _BV(COM0A1);
constexpr uint8_t kComRight = _BV(COM0B1);
constexpr uint8_t kWgmA = static_cast<uint8_t>(_BV(WGM01) | _BV(WGM00));  // mode 3: fast PWM
#endif
}  // namespace

void motor_init() {
  HM_PIN_PWM_PORT = static_cast<uint8_t>(HM_PIN_PWM_PORT &
                                         ~(_BV(HM_PIN_PWM_LEFT_BIT) | _BV(HM_PIN_PWM_RIGHT_BIT)));
  HM_PIN_PWM_DDR =
      static_cast<uint8_t>(HM_PIN_PWM_DDR | _BV(HM_PIN_PWM_LEFT_BIT) | _BV(HM_PIN_PWM_RIGHT_BIT));
  HM_PIN_DIR_DDR =
      static_cast<uint8_t>(HM_PIN_DIR_DDR | _BV(HM_PIN_DIR_LEFT_BIT) | _BV(HM_PIN_DIR_RIGHT_BIT));
  HM_PWM_TCCRA = kWgmA;  // outputs disconnected until a non-zero duty
#if HM_MOTOR_TIMER4
  TCCR4B = static_cast<uint8_t>(_BV(WGM42) | _BV(CS41));
#else
  TCCR0B = _BV(CS01);
#endif
  HM_PIN_SERVO_DDR = static_cast<uint8_t>(HM_PIN_SERVO_DDR | _BV(HM_PIN_SERVO_BIT));
#if HM_SERVO_TIMER5
  TCCR5B = 0;
  ICR5 = kTimer1Top;
  OCR5A = kServoCentreTicks;
  TCNT5 = 0;
  TCCR5A = static_cast<uint8_t>(_BV(COM5A1) | _BV(WGM51));             // non-inverting, mode 14
  TCCR5B = static_cast<uint8_t>(_BV(WGM53) | _BV(WGM52) | _BV(CS51));  // clk/8
#else
  OCR1A = kServoCentreTicks;
  TCCR1A = static_cast<uint8_t>(TCCR1A | _BV(COM1A1));  // non-inverting PWM on OC1A
#endif
}

}  // namespace avr

namespace hal {

void motor_set(int16_t left_duty, int16_t right_duty) {
  const uint8_t ml = avr::magnitude(left_duty);
  const uint8_t mr = avr::magnitude(right_duty);
  const uint8_t sreg = SREG;
  cli();
  uint8_t dir = HM_PIN_DIR_PORT;
  dir = static_cast<uint8_t>(left_duty >= 0 ? dir | _BV(HM_PIN_DIR_LEFT_BIT)
                                            : dir & ~_BV(HM_PIN_DIR_LEFT_BIT));
  dir = static_cast<uint8_t>(right_duty >= 0 ? dir | _BV(HM_PIN_DIR_RIGHT_BIT)
                                             : dir & ~_BV(HM_PIN_DIR_RIGHT_BIT));
  HM_PIN_DIR_PORT = dir;
  HM_PWM_OCR_LEFT = ml;
  HM_PWM_OCR_RIGHT = mr;
  // Fast PWM still emits a 1-tick pulse at OCR = 0: disconnect the output (pin low) instead.
  uint8_t com = static_cast<uint8_t>(HM_PWM_TCCRA & ~(avr::kComLeft | avr::kComRight));
  if (ml != 0) com = static_cast<uint8_t>(com | avr::kComLeft);
  if (mr != 0) com = static_cast<uint8_t>(com | avr::kComRight);
  HM_PWM_TCCRA = com;
  SREG = sreg;
}

void servo_set(int16_t angle_bam) {
  const int32_t a = angle_bam < -16384 ? -16384 : (angle_bam > 16384 ? 16384 : angle_bam);
  const uint16_t ticks = static_cast<uint16_t>(avr::kServoCentreTicks + a * 1000 / 16384);
  const uint8_t sreg = SREG;
  cli();
#if HM_SERVO_TIMER5
  OCR5A = ticks;  // double-buffered by the timer: takes effect at the next 20 ms frame
#else
  OCR1A = ticks;
#endif
  SREG = sreg;
}

}  // namespace hal
}  // namespace hm
