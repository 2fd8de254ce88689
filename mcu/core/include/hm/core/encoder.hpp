/// @file
/// Wheel encoder decoding. quad_step() is the quadrature state table the ports call from their
/// encoder interrupts; EncoderTracker turns the ports' wrapping 16-bit counters (hal::encoder_read)
/// into 32-bit signed counts, applying the motor direction for single-channel encoders.
#pragma once
#include <stdint.h>

#include "hm/hal/encoder.hpp"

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
class EncoderTracker {
 public:
  /// @p quadrature: true when the port decodes A/B (counters are signed), false for
  /// single-channel encoders (counters only increase; the direction comes from
  /// set_motor_direction()). Starts from a zero baseline; call reset() with the first reading.
  explicit EncoderTracker(bool quadrature = true);

  /// Takes @p raw as the new baseline: totals and the invalid count restart at 0.
  void reset(const hal::EncoderCounts& raw);

  /// Records the last motor command (signed duties as given to hal::motor_set). For
  /// single-channel encoders, counts are added in the direction of the last non-zero duty of that
  /// side (a coasting wheel keeps turning the way it was driven). No effect for quadrature.
  void set_motor_direction(int16_t left_duty, int16_t right_duty);

  /// Consumes a new reading @p raw; returns the signed count change of each wheel since the
  /// previous update() or reset(). Totals wrap modulo 2^32 (never undefined).
  WheelCounts update(const hal::EncoderCounts& raw);

  /// Signed counts since reset().
  WheelCounts total() const { return total_; }

  /// Invalid quadrature transitions since reset() (missed edges; wraps at 65536).
  uint16_t invalid_transitions() const { return invalid_; }

 private:
  hal::EncoderCounts last_;
  WheelCounts total_;
  uint16_t invalid_;
  int8_t dir_left_;
  int8_t dir_right_;
  bool quadrature_;
};

}  // namespace hm
