/// @file
/// Wheel encoder decoding. quad_step() is the quadrature state table the ports call from their
/// encoder interrupts; EncoderTracker turns the ports' wrapping 16-bit counters (hal::encoder_read)
/// into 32-bit signed counts, applying the motor direction for single-channel encoders.
#pragma once
#include <stdint.h>

#include "hm/hal/encoder.hpp"
#include "hm/hal/motor.hpp"

namespace hm {

/// quad_step() result for an impossible transition (both channels changed: an edge was missed).
constexpr int8_t kQuadInvalid = 2;

/// Quadrature state table indexed by (previous_ab << 2) | current_ab, where ab = (A << 1) | B.
/// Forward (+1) is the Gray sequence 00 -> 01 -> 11 -> 10 -> 00.
// clang-format off
constexpr int8_t kQuadStepTable[16] = {
    0,            +1,           -1,           kQuadInvalid,  // from 00
    -1,           0,            kQuadInvalid, +1,            // from 01
    +1,           kQuadInvalid, 0,            -1,            // from 10
    kQuadInvalid, -1,           +1,           0,             // from 11
};
// clang-format on

/// One quadrature transition from @p prev_ab to @p cur_ab (each 0..3, bit 1 = A, bit 0 = B;
/// higher bits ignored). Returns +1 (forward), -1 (backward), 0 (no change) or kQuadInvalid.
inline int8_t quad_step(uint8_t prev_ab, uint8_t cur_ab) {
  return kQuadStepTable[((prev_ab & 3u) << 2) | (cur_ab & 3u)];
}

/// Signed count change of both wheels.
struct WheelCounts {
  int32_t left;
  int32_t right;
};

/// Extends the HAL's wrapping 16-bit counters to 32-bit signed totals. Call update() at least
/// once per 32767 counts of either wheel (at 0.15 mm/count that is 4.9 m of travel) so that the
/// 16-bit difference is unambiguous.
///
/// Single-channel encoders count edges, not direction. A wheel told to reverse keeps turning the
/// old way while its motor decelerates (time constant motor_tau_ms), so taking the direction
/// from the new command at once counts those edges backwards: about 9 mm of travel per wheel
/// after a reversal from full speed at tau = 80 ms, some 5 degrees of heading on a 0.2 m wheel
/// base, and the behaviours reverse a wheel many times a minute. The tracker therefore runs the
/// motor's first-order lag on the commanded duty and gives each update's edges the sign of the
/// modelled wheel's mean speed over the interval. The lag is stepped by the trapezoid rule: the
/// speed moves by dt / (tau + dt / 2) of its gap to the command (1 - exp(-dt / tau) to within
/// 0.1 % at dt = tau / 8, the whole gap from dt = 2 tau on), in rounded 1/64 steps of at least one
/// duty unit, so it never overshoots and reaches the command. A command takes effect from the
/// previous update() (at most one sense period early).
class EncoderTracker {
 public:
  /// Largest motor time constant the 16-bit lag model takes (ms); larger values are clamped.
  static constexpr uint16_t kMaxMotorTauMs = 255;

  /// @p quadrature: true when the port decodes A/B (counters are signed), false for
  /// single-channel encoders (counters only increase; the direction comes from the motor
  /// command through the motor's lag, @p motor_tau_ms in [0, kMaxMotorTauMs], 0 = none: the last
  /// non-zero command's sign). Starts from a zero baseline; call reset() with the first reading.
  explicit EncoderTracker(bool quadrature = true, uint16_t motor_tau_ms = 0);

  /// Takes @p raw, read at @p now_ms (ms; 0 when the caller's clock starts there), as the new
  /// baseline: totals and the invalid count restart at 0; the modelled wheel speeds at rest.
  void reset(const hal::EncoderCounts& raw, uint32_t now_ms = 0);

  /// Records the motor command (signed duties as given to hal::motor_set, clamped to
  /// +-kMotorDutyMax). For single-channel encoders a wheel at rest (modelled speed 0) keeps the
  /// direction it last turned (a coasting wheel turns the way it was driven). No effect for
  /// quadrature.
  void set_motor_direction(int16_t left_duty, int16_t right_duty);

  /// Consumes a new reading @p raw taken at @p now_ms (ms, wrapping; the same clock as reset());
  /// returns the signed count change of each wheel since the previous update() or reset().
  /// Totals wrap modulo 2^32 (never undefined).
  WheelCounts update(const hal::EncoderCounts& raw, uint32_t now_ms);

  /// Signed counts since reset().
  WheelCounts total() const { return total_; }

  /// Invalid quadrature transitions since reset() (missed edges; wraps at 65536).
  uint16_t invalid_transitions() const { return invalid_; }

 private:
  /// One wheel's motor lag over dt_ms: speed_duty steps towards cmd_duty; returns the direction
  /// (+1 / -1) of the mean speed over the step, @p dir when it is 0.
  int8_t advance(int16_t& speed_duty, int16_t cmd_duty, uint32_t dt_ms, int8_t dir) const;

  hal::EncoderCounts last_;
  WheelCounts total_;
  uint32_t last_ms_;
  uint16_t invalid_;
  uint16_t motor_tau_ms_;
  int16_t cmd_left_;  // last commands, duty units
  int16_t cmd_right_;
  int16_t speed_left_;  // modelled wheel speeds, duty units
  int16_t speed_right_;
  int8_t dir_left_;
  int8_t dir_right_;
  bool quadrature_;
};

}  // namespace hm
