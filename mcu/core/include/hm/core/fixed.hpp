/// @file
/// Fixed-point arithmetic for the firmware: binary angles, Q15 sin/cos from a table, atan2,
/// integer square root and explicit rounding. No float anywhere; the same inputs give the same
/// bits on x86-64, AVR and Cortex-M (all intermediate widths are spelled out, nothing depends on
/// the width of `int`). Every function is defined for every input value (no signed overflow).
///
/// Formats used across the firmware:
/// - binary angle `*_bam`: uint16_t, 65536 = one turn, counter-clockwise positive, wraps for free;
///   a signed difference is bam_diff().
/// - Q15 `*_q15`: int16_t value / 32768.
/// - positions in integer millimetres `*_mm` (int32_t for world positions) and, where sub-mm
///   resolution matters for odometry, Q8 millimetres `*_mm_q8` (int32_t, value / 256 mm).
///
/// Worst errors, measured over the whole input domain by tests/core/fixed_test.cpp against a
/// double-precision reference (design and budget at the end of fixed.cpp):
/// - sin_q15 / cos_q15: at most 1 LSB of Q15 against 32768 sin (all 65536 angles); errors above
///   0.83 LSB occur only next to +-90 degrees, where 32768 sin saturates to 32767 (against
///   min(32768 sin, 32767) the worst is 0.83 LSB). Flash: one 257-entry table, 514 bytes.
/// - atan2_bam: at most 1 bam = 0.0055 degrees (measured 0.79 bam over a dense grid, all 65536
///   directions at four radii, and INT32_MIN / INT32_MAX). Flash: one 257-entry table, 514 bytes.
/// - isqrt_u32: exact floor(sqrt(v)).
/// - round_shift_i32, mul_q15, div_round_i32: exact (correctly rounded, half away from zero).
///
/// ATmega2560 cost at -Os (cycles incl. call, simavr, tests/target/avr/fixed_cycles.cpp):
/// sin_q15/cos_q15 ~230, atan2_bam ~1000-1500, isqrt_u32 ~700, mul_q15 ~275,
/// round_shift_i32 50-520 (grows with the shift), div_round_i32 ~710.
#pragma once
#include <stdint.h>

namespace hm {

/// Binary angle: 65536 = one full turn. 16384 = 90 degrees.
using bam16_t = uint16_t;

constexpr bam16_t kBamQuarterTurn = 16384u;
constexpr bam16_t kBamHalfTurn = 32768u;
/// 1.0 in Q15 (not representable in int16_t; sin/cos saturate at 32767).
constexpr int32_t kQ15One = 32768;

/// Signed shortest difference a - b of two binary angles, in [-32768, 32767] bam.
constexpr int16_t bam_diff(bam16_t a, bam16_t b) {
  return static_cast<int16_t>(static_cast<uint16_t>(a - b) >= 32768u
                                  ? static_cast<int32_t>(static_cast<uint16_t>(a - b)) - 65536
                                  : static_cast<int32_t>(static_cast<uint16_t>(a - b)));
}

/// Degrees (integer) to binary angle, rounded to nearest. Any int32 input, wraps modulo a turn.
constexpr bam16_t bam_from_deg(int32_t deg) {
  return static_cast<bam16_t>(static_cast<uint32_t>(((deg % 360) + 360) % 360 * 65536L + 180) /
                              360u);
}

/// sin(angle) in Q15, range [-32767, 32767], error <= 1 LSB. Any input (binary angles wrap).
/// sin_q15(-a) == -sin_q15(a) exactly.
int16_t sin_q15(bam16_t angle_bam);
/// cos(angle) in Q15, range [-32767, 32767], error <= 1 LSB. Any input; equals sin_q15(a + 16384).
int16_t cos_q15(bam16_t angle_bam);

/// atan2(y, x) as a binary angle, CCW from +x, error <= 1 bam. Any inputs including INT32_MIN;
/// the units of y and x only need to agree. atan2_bam(0, 0) returns 0.
bam16_t atan2_bam(int32_t y, int32_t x);

/// floor(sqrt(v)) for any 32-bit v; exact. Range [0, 65535].
uint16_t isqrt_u32(uint32_t v);

/// v / 2^shift rounded to nearest, halves away from zero; @p shift in 0..31 (HM_ASSERT 0x0101).
/// Defined for every int32_t input (no signed overflow); the one rounding helper of the firmware.
int32_t round_shift_i32(int32_t v, uint8_t shift);

/// a * b_q15 / 32768 rounded to nearest (halves away from zero), exact for every input; the
/// single unrepresentable result (INT32_MIN * -32768 / 32768 = 2^31) saturates to INT32_MAX.
/// Uses only 32-bit arithmetic (two 32x16 products), so it is cheap on AVR.
int32_t mul_q15(int32_t a, int16_t b_q15);

/// num / den rounded to nearest, halves away from zero. @p den must not be 0 (HM_ASSERT 0x0102).
/// The single unrepresentable result (INT32_MIN / -1) saturates to INT32_MAX.
int32_t div_round_i32(int32_t num, int32_t den);

/// Q8 millimetres (value / 256 mm) to whole millimetres, rounded (round_shift_i32(v, 8)).
int32_t mm_from_mm_q8(int32_t v_mm_q8);

/// Whole millimetres to Q8 millimetres; saturates to the int32_t range (|v| > 8388607 mm).
int32_t mm_q8_from_mm(int32_t v_mm);

}  // namespace hm
