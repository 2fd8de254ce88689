/// @file
/// Fixed-point arithmetic for the firmware: binary angles, Q15 sin/cos from a table, atan2,
/// integer square root and explicit rounding. No float anywhere; the same inputs give the same
/// bits on x86-64, AVR and Cortex-M (all intermediate widths are spelled out, nothing depends on
/// the width of `int`).
///
/// Formats used across the firmware:
/// - binary angle `*_bam`: uint16_t, 65536 = one turn, counter-clockwise positive, wraps for free;
///   a signed difference is the int16_t cast of the unsigned difference.
/// - Q15 `*_q15`: int16_t value / 32768.
/// - positions in integer millimetres `*_mm` (int32_t for world positions) and, where sub-mm
///   resolution matters for odometry, Q8 millimetres `*_mm_q8` (int32_t, value / 256 mm).
///
/// Worst errors (measured over the whole input domain by tests/core/fixed_test.cpp; filled in by
/// the implementation):
/// - sin_q15 / cos_q15: see the implementation's header comment in fixed.cpp.
/// - atan2_bam: see fixed.cpp.
/// - isqrt_u32: exact floor(sqrt(v)).
#pragma once
#include <stdint.h>

namespace hm {

/// Binary angle: 65536 = one full turn. 16384 = 90 degrees.
using bam16_t = uint16_t;

constexpr bam16_t kBamQuarterTurn = 16384u;
constexpr bam16_t kBamHalfTurn = 32768u;
constexpr int32_t kQ15One = 32768;

/// Signed shortest difference a - b of two binary angles, in [-32768, 32767] bam.
constexpr int16_t bam_diff(bam16_t a, bam16_t b) {
  return static_cast<int16_t>(static_cast<uint16_t>(a - b) >= 32768u
                                  ? static_cast<int32_t>(static_cast<uint16_t>(a - b)) - 65536
                                  : static_cast<int32_t>(static_cast<uint16_t>(a - b)));
}

/// Degrees (integer) to binary angle, rounded to nearest. Any int32 input, wraps modulo a turn.
constexpr bam16_t bam_from_deg(int32_t deg) {
  return static_cast<bam16_t>(static_cast<uint32_t>(((deg % 360) + 360) % 360 * 65536L + 180) / 360u);
}

/// sin(angle) in Q15, range [-32767, 32767]. Any input (binary angles wrap).
int16_t sin_q15(bam16_t angle_bam);
/// cos(angle) in Q15, range [-32767, 32767]. Any input.
int16_t cos_q15(bam16_t angle_bam);

/// atan2(y, x) as a binary angle, CCW from +x. Any inputs; atan2(0, 0) returns 0.
bam16_t atan2_bam(int32_t y, int32_t x);

/// floor(sqrt(v)) for any 32-bit v; exact.
uint16_t isqrt_u32(uint32_t v);

/// Arithmetic right shift by @p shift bits (0..31) rounding half away from zero.
/// Defined for every int32_t input (no signed overflow); the one rounding helper of the firmware.
int32_t round_shift_i32(int32_t v, uint8_t shift);

/// (a * b_q15) / 32768 rounded (half away from zero), for |a| < 2^31 / 32768 * 32768;
/// the product is formed in int64_t on the host and int32_t+shift on targets identically.
int32_t mul_q15(int32_t a, int16_t b_q15);

/// Integer division rounding half away from zero. @p den must not be 0 (HM_ASSERT).
int32_t div_round_i32(int32_t num, int32_t den);

}  // namespace hm
