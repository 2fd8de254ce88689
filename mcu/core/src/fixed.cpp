/// @file
/// Fixed-point core: sin/cos tables, atan2, isqrt and the rounding helpers (contracts in
/// hm/core/fixed.hpp, table design and error budget at the end of this file).
///
/// HM_ASSERT ids of this module: 0x0101 round_shift_i32 shift > 31, 0x0102 div_round_i32 den == 0.
#include "hm/core/fixed.hpp"

#include "hm/core/assert.hpp"

// The one place in mcu/core that knows about the AVR: its tables must stay in flash (the
// ATmega328P has 2 KB of RAM) and flash is a separate address space read with pgm_read_word.
// That reaches the first 64 KB of flash, where avr-ld puts .progmem data (right after the
// vectors), also on the 256 KB ATmega2560. Elsewhere a const array is already in flash
// (Cortex-M) or it does not matter (host).
#if defined(__AVR__)
#include <avr/pgmspace.h>
#define HM_FIXED_TABLE_ATTR PROGMEM
#else
#define HM_FIXED_TABLE_ATTR
#endif

namespace hm {
namespace {

/// Quarter-wave sine: entry i = min(65535, round(65536 * sin(i * 90deg / 256))), i = 0..256.
const uint16_t kSinQ16[257] HM_FIXED_TABLE_ATTR = {
    0,     402,   804,   1206,  1608,  2010,  2412,  2814,  3216,  3617,  4019,  4420,  4821,
    5222,  5623,  6023,  6424,  6824,  7224,  7623,  8022,  8421,  8820,  9218,  9616,  10014,
    10411, 10808, 11204, 11600, 11996, 12391, 12785, 13180, 13573, 13966, 14359, 14751, 15143,
    15534, 15924, 16314, 16703, 17091, 17479, 17867, 18253, 18639, 19024, 19409, 19792, 20175,
    20557, 20939, 21320, 21699, 22078, 22457, 22834, 23210, 23586, 23961, 24335, 24708, 25080,
    25451, 25821, 26190, 26558, 26925, 27291, 27656, 28020, 28383, 28745, 29106, 29466, 29824,
    30182, 30538, 30893, 31248, 31600, 31952, 32303, 32652, 33000, 33347, 33692, 34037, 34380,
    34721, 35062, 35401, 35738, 36075, 36410, 36744, 37076, 37407, 37736, 38064, 38391, 38716,
    39040, 39362, 39683, 40002, 40320, 40636, 40951, 41264, 41576, 41886, 42194, 42501, 42806,
    43110, 43412, 43713, 44011, 44308, 44604, 44898, 45190, 45480, 45769, 46056, 46341, 46624,
    46906, 47186, 47464, 47741, 48015, 48288, 48559, 48828, 49095, 49361, 49624, 49886, 50146,
    50404, 50660, 50914, 51166, 51417, 51665, 51911, 52156, 52398, 52639, 52878, 53114, 53349,
    53581, 53812, 54040, 54267, 54491, 54714, 54934, 55152, 55368, 55582, 55794, 56004, 56212,
    56418, 56621, 56823, 57022, 57219, 57414, 57607, 57798, 57986, 58172, 58356, 58538, 58718,
    58896, 59071, 59244, 59415, 59583, 59750, 59914, 60075, 60235, 60392, 60547, 60700, 60851,
    60999, 61145, 61288, 61429, 61568, 61705, 61839, 61971, 62101, 62228, 62353, 62476, 62596,
    62714, 62830, 62943, 63054, 63162, 63268, 63372, 63473, 63572, 63668, 63763, 63854, 63944,
    64031, 64115, 64197, 64277, 64354, 64429, 64501, 64571, 64639, 64704, 64766, 64827, 64884,
    64940, 64993, 65043, 65091, 65137, 65180, 65220, 65259, 65294, 65328, 65358, 65387, 65413,
    65436, 65457, 65476, 65492, 65505, 65516, 65525, 65531, 65535, 65535,
};

/// atan on [0, 1] in quarter bam: entry i = round(atan(i / 256) * 4 * 65536 / (2 pi)), i = 0..256.
const uint16_t kAtanQbam[257] HM_FIXED_TABLE_ATTR = {
    0,     163,   326,   489,   652,   815,   978,   1141,  1303,  1466,  1629,  1792,  1954,
    2117,  2279,  2442,  2604,  2767,  2929,  3091,  3253,  3415,  3577,  3738,  3900,  4061,
    4223,  4384,  4545,  4706,  4867,  5028,  5188,  5349,  5509,  5669,  5829,  5989,  6148,
    6308,  6467,  6626,  6784,  6943,  7101,  7260,  7418,  7575,  7733,  7890,  8047,  8204,
    8361,  8517,  8673,  8829,  8985,  9140,  9296,  9450,  9605,  9759,  9914,  10067, 10221,
    10374, 10527, 10680, 10832, 10984, 11136, 11287, 11439, 11590, 11740, 11890, 12040, 12190,
    12339, 12488, 12637, 12785, 12933, 13081, 13228, 13375, 13522, 13668, 13814, 13959, 14105,
    14249, 14394, 14538, 14682, 14825, 14968, 15111, 15253, 15395, 15537, 15678, 15819, 15960,
    16100, 16239, 16379, 16518, 16656, 16794, 16932, 17069, 17206, 17343, 17479, 17615, 17750,
    17885, 18020, 18154, 18288, 18421, 18554, 18687, 18819, 18951, 19083, 19213, 19344, 19474,
    19604, 19733, 19862, 19991, 20119, 20247, 20374, 20501, 20627, 20753, 20879, 21004, 21129,
    21254, 21378, 21501, 21624, 21747, 21870, 21992, 22113, 22234, 22355, 22475, 22595, 22714,
    22834, 22952, 23070, 23188, 23306, 23423, 23539, 23655, 23771, 23886, 24001, 24116, 24230,
    24344, 24457, 24570, 24682, 24795, 24906, 25017, 25128, 25239, 25349, 25459, 25568, 25677,
    25785, 25893, 26001, 26108, 26215, 26321, 26427, 26533, 26638, 26743, 26848, 26952, 27056,
    27159, 27262, 27364, 27467, 27568, 27670, 27771, 27871, 27972, 28072, 28171, 28270, 28369,
    28467, 28565, 28663, 28760, 28857, 28953, 29050, 29145, 29241, 29336, 29430, 29525, 29619,
    29712, 29805, 29898, 29991, 30083, 30175, 30266, 30357, 30448, 30538, 30628, 30718, 30807,
    30896, 30985, 31073, 31161, 31248, 31336, 31423, 31509, 31595, 31681, 31767, 31852, 31937,
    32022, 32106, 32190, 32273, 32357, 32439, 32522, 32604, 32686, 32768,
};

/// Entry @p i of a table above.
inline uint16_t table_at(const uint16_t* table, uint16_t i) {
#if defined(__AVR__)
  return pgm_read_word(table + i);
#else
  return table[i];
#endif
}

/// Linear interpolation in a 257-entry increasing table at i + f / 2^frac_bits, unrounded, in
/// units of table / 2^frac_bits. (table[i+1] - table[i]) * f stays below 2^16 for both tables.
inline uint32_t interpolate(const uint16_t* table, uint16_t i, uint16_t f, uint8_t frac_bits) {
  const uint16_t y0 = table_at(table, i);
  uint32_t v = static_cast<uint32_t>(y0) << frac_bits;
  if (f != 0) {
    const uint16_t dy = static_cast<uint16_t>(table_at(table, static_cast<uint16_t>(i + 1u)) - y0);
    v += static_cast<uint16_t>(dy * f);
  }
  return v;
}

/// sin of r / 65536 turn for r in [0, 16384], in Q15, range [0, 32767].
int16_t quarter_sin_q15(uint16_t r_bam) {
  // Q16 table, 6 fraction bits: value in 2^-22 units; one rounding down to Q15 (2^-15).
  const uint32_t v = interpolate(kSinQ16, static_cast<uint16_t>(r_bam >> 6),
                                 static_cast<uint16_t>(r_bam & 63u), 6);
  const uint32_t q15 = (v + 64u) >> 7;
  return static_cast<int16_t>(q15 > 32767u ? 32767u : q15);
}

/// a * b as a 16x16->32 product. Out of line because avr-gcc 5.4 at -Os otherwise widens both
/// operands and calls the 32x32 multiply (about 4x slower on AVR); elsewhere it is one multiply.
__attribute__((noinline)) uint32_t mul_u16(uint16_t a, uint16_t b) {
  return static_cast<uint32_t>(a) * b;
}

/// |v| as an unsigned value, defined for INT32_MIN.
inline uint32_t magnitude_u32(int32_t v) {
  return v < 0 ? 0u - static_cast<uint32_t>(v) : static_cast<uint32_t>(v);
}

/// Magnitude @p m with the sign of @p negative back as int32_t; +2^31 saturates to INT32_MAX.
inline int32_t apply_sign(uint32_t m, bool negative) {
  if (negative) {
    return m >= 0x80000000u ? INT32_MIN : -static_cast<int32_t>(m);
  }
  return m > 0x7FFFFFFFu ? INT32_MAX : static_cast<int32_t>(m);
}

}  // namespace

int16_t sin_q15(bam16_t angle_bam) {
  const uint16_t r = static_cast<uint16_t>(angle_bam & 0x3FFFu);
  const uint8_t quadrant = static_cast<uint8_t>(angle_bam >> 14);
  const int16_t s = quarter_sin_q15((quadrant & 1u) ? static_cast<uint16_t>(16384u - r) : r);
  return (quadrant & 2u) ? static_cast<int16_t>(-s) : s;
}

int16_t cos_q15(bam16_t angle_bam) {
  return sin_q15(static_cast<bam16_t>(angle_bam + kBamQuarterTurn));
}

bam16_t atan2_bam(int32_t y, int32_t x) {
  const uint32_t ax = magnitude_u32(x);
  const uint32_t ay = magnitude_u32(y);
  if (ax == 0 && ay == 0) return 0;
  // Octant reduction: num <= den, den > 0.
  const bool steep = ay > ax;
  uint32_t num = steep ? ax : ay;
  uint32_t den = steep ? ay : ax;
  // Bring den below 2^16, rounding both to nearest (add the last bit shifted out), so that
  // num * 2^16 / den is a 32-bit division. One-bit shifts are the cheap ones on AVR.
  uint32_t num_half = 0;
  uint32_t den_half = 0;
  while (den > 0xFFFFu) {
    num_half = num & 1u;
    den_half = den & 1u;
    num >>= 1;
    den >>= 1;
  }
  num += num_half;
  den += den_half;
  // ratio = num / den in Q16, range [0, 65536]; den >= 2^15 whenever a shift happened.
  const uint32_t ratio_q16 = num >= den ? 65536u : ((num << 16) + (den >> 1)) / den;
  // atan(ratio) in quarter bam with 8 fraction bits; one rounding down to bam (2^-10).
  const uint32_t v = interpolate(kAtanQbam, static_cast<uint16_t>(ratio_q16 >> 8),
                                 static_cast<uint16_t>(ratio_q16 & 0xFFu), 8);
  uint16_t a = static_cast<uint16_t>((v + 512u) >> 10);  // [0, 8192]
  if (steep) a = static_cast<uint16_t>(kBamQuarterTurn - a);
  if (x < 0) a = static_cast<uint16_t>(kBamHalfTurn - a);
  if (y < 0) a = static_cast<uint16_t>(0u - a);
  return a;
}

uint16_t isqrt_u32(uint32_t v) {
  // Digit-by-digit (two bits of v per result bit), exact floor.
  uint32_t rem = v;
  uint32_t root = 0;
  uint32_t bit = uint32_t{1} << 30;
  while (bit > rem) bit >>= 2;
  while (bit != 0) {
    if (rem >= root + bit) {
      rem -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  return static_cast<uint16_t>(root);
}

int32_t round_shift_i32(int32_t v, uint8_t shift) {
  HM_ASSERT(0x0101, shift <= 31);
  if (shift == 0) return v;
  // floor((|v| + 2^(s-1)) / 2^s) = (floor(|v| / 2^(s-1)) + 1) / 2: one variable shift (a loop
  // on AVR) instead of two, and nothing exceeds 2^31 + 1.
  const uint32_t m = ((magnitude_u32(v) >> (shift - 1u)) + 1u) >> 1;
  return apply_sign(m, v < 0);
}

int32_t mul_q15(int32_t a, int16_t b_q15) {
  // |a| * |b| = (hi * 2^16 + lo) * mb with hi, lo, mb < 2^16, formed as two 16x16 products:
  // hi * mb <= 2^30 and lo * mb < 2^31. Then (|a| * |b| + 2^14) >> 15 = 2 * hi * mb + (t >> 15)
  // with t = lo * mb + 2^14, because hi * mb * 2^16 is a multiple of 2^15.
  const uint32_t ma = magnitude_u32(a);
  const uint16_t mb = static_cast<uint16_t>(magnitude_u32(b_q15));  // <= 32768
  const uint32_t hi = mul_u16(static_cast<uint16_t>(ma >> 16), mb);
  const uint32_t t = mul_u16(static_cast<uint16_t>(ma), mb) + (uint32_t{1} << 14);
  // t >> 15 written as 2 * (t >> 16) + bit 15: byte moves instead of a 15-step shift on AVR.
  const uint32_t m = ((hi + (t >> 16)) << 1) | (static_cast<uint16_t>(t) >> 15);
  return apply_sign(m, (a < 0) != (b_q15 < 0));
}

int32_t div_round_i32(int32_t num, int32_t den) {
  HM_ASSERT(0x0102, den != 0);
  const uint32_t mn = magnitude_u32(num);
  const uint32_t md = magnitude_u32(den);
  uint32_t q = mn / md;
  const uint32_t r = mn % md;
  if (r >= md - r) ++q;  // 2 r >= md, written so that it cannot overflow
  return apply_sign(q, (num < 0) != (den < 0));
}

int32_t mm_from_mm_q8(int32_t v_mm_q8) {
  return round_shift_i32(v_mm_q8, 8);
}

int32_t mm_q8_from_mm(int32_t v_mm) {
  if (v_mm > (INT32_MAX >> 8)) return INT32_MAX;
  if (v_mm < (INT32_MIN >> 8)) return INT32_MIN;
  return static_cast<int32_t>(static_cast<uint32_t>(v_mm) << 8);
}

}  // namespace hm

// Design and error budget
// -----------------------
// sin/cos. One quarter wave (0..90 degrees) in 256 steps of 64 bam, stored in Q16 (unsigned, one
// bit finer than the Q15 result; 65536 * sin(90deg) saturates to 65535), 257 entries = 514 bytes
// of flash. Quadrants come from the top two angle bits by symmetry, so sin(-a) = -sin(a) exactly
// and |result| <= 32767. Between entries we interpolate linearly with the 6 low angle bits and
// round once to Q15. Budget in Q15 LSB: table rounding 0.25, chord sag of the linear
// interpolation h^2/8 * 32768 = 0.15 (h = 2 pi / 1024), final rounding 0.5; measured worst
// 0.83 LSB against min(32768 sin, 32767), i.e. every result is within 1 LSB of 32768 sin.
//
// atan2. Magnitudes in uint32_t (so INT32_MIN is fine), swapped so that num <= den, which leaves
// an angle in [0, 45] degrees. Both are shifted right, rounding to nearest, until den <= 2^16
// (relative error <= 2^-16 each, at most 0.17 bam), the ratio num / den is one rounded 32/32
// division to Q16 (<= 0.08 bam), and atan of the ratio is linear interpolation in a 257-entry table
// in quarter bam (table + sag + final rounding: 0.63 bam measured over all 65537 ratios). The
// octant is then unfolded with 90 - a, 180 - a and -a, all exact in uint16_t. Measured worst over
// the test grids: 0.79 bam. Cost on AVR: one call of libgcc's 32-bit division plus a few shifts; no
// 64-bit arithmetic.
//
// mul_q15 avoids int64_t (slow on AVR) by splitting |a| into 16-bit halves (two 16x16
// products). round_shift_i32, mul_q15 and div_round_i32 all work on magnitudes in uint32_t and
// put the sign back last, which is what makes "half away from zero" symmetric and INT32_MIN safe.
//
// The tables were produced with (Python 3):
//   [min(65535, round(65536 * math.sin(i * math.pi / 512))) for i in range(257)]
//   [round(math.atan(i / 256) * 4 * 65536 / (2 * math.pi)) for i in range(257)]
// tests/core/fixed_test.cpp checks the functions, and so the tables, against <cmath>.
