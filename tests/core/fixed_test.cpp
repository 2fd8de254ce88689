// Tests of hm/core/fixed.hpp against double-precision and 64-bit integer references.
//
// Worst errors asserted here (and stated in fixed.hpp):
//   sin_q15 / cos_q15 : <= 1 LSB of Q15 against 32768 sin over all 65536 angles, and <= 0.84 LSB
//                       against min(32768 sin, 32767) (measured 0.826).
//   atan2_bam         : <= 1 bam over dense grids of (y, x) including INT32_MIN / INT32_MAX,
//                       all quadrants and axes (measured 0.79; the test prints it).
//   isqrt_u32         : exact (r^2 <= v < (r+1)^2) exhaustively up to 2^20, at every square and
//                       its neighbours, and on random values up to UINT32_MAX.
//   rounding helpers  : exact, against int64_t references and hand-worked values.
#include "hm/core/fixed.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kBamPerRad = 65536.0 / (2.0 * kPi);

// ---------------------------------------------------------------- sin / cos

TEST(Fixed, SinCosAllAnglesWithinOneLsb) {
  double worst = 0.0;
  double worst_clamped = 0.0;
  double worst_cos = 0.0;
  for (uint32_t a = 0; a < 65536u; ++a) {
    const double rad = static_cast<double>(a) * 2.0 * kPi / 65536.0;
    const double s_ref = 32768.0 * std::sin(rad);
    const double c_ref = 32768.0 * std::cos(rad);
    const int16_t s = hm::sin_q15(static_cast<hm::bam16_t>(a));
    const int16_t c = hm::cos_q15(static_cast<hm::bam16_t>(a));
    worst = std::max(worst, std::fabs(s - s_ref));
    worst_clamped =
        std::max(worst_clamped, std::fabs(s - std::max(-32767.0, std::min(32767.0, s_ref))));
    worst_cos = std::max(worst_cos, std::fabs(c - c_ref));
    ASSERT_GE(s, -32767) << a;
    ASSERT_LE(s, 32767) << a;
  }
  std::printf("sin_q15 worst |err| = %.4f LSB (vs clamped reference %.4f), cos_q15 %.4f LSB\n",
              worst, worst_clamped, worst_cos);
  EXPECT_LE(worst, 1.0);
  EXPECT_LE(worst_cos, 1.0);
  EXPECT_LE(worst_clamped, 0.84);
}

TEST(Fixed, SinCosSymmetriesAreExact) {
  for (uint32_t a = 0; a < 65536u; ++a) {
    const auto b = static_cast<hm::bam16_t>(a);
    const auto neg = static_cast<hm::bam16_t>(0u - a);
    ASSERT_EQ(hm::sin_q15(neg), -hm::sin_q15(b)) << a;
    ASSERT_EQ(hm::cos_q15(neg), hm::cos_q15(b)) << a;
    ASSERT_EQ(hm::cos_q15(b), hm::sin_q15(static_cast<hm::bam16_t>(a + 16384u))) << a;
    ASSERT_EQ(hm::sin_q15(static_cast<hm::bam16_t>(32768u - a)), hm::sin_q15(b)) << a;
  }
}

TEST(Fixed, SinCosAxesAndDiagonals) {
  // Axes are exact (full scale saturates at 32767); 45 degrees is within 1 LSB of 23170.475.
  const hm::bam16_t axes[] = {0, 16384, 32768, 49152};
  const int16_t sin_expected[] = {0, 32767, 0, -32767};
  const int16_t cos_expected[] = {32767, 0, -32767, 0};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(hm::sin_q15(axes[i]), sin_expected[i]) << axes[i];
    EXPECT_EQ(hm::cos_q15(axes[i]), cos_expected[i]) << axes[i];
  }
  for (uint32_t a : {8192u, 24576u, 40960u, 57344u}) {
    const auto d = static_cast<hm::bam16_t>(a);
    EXPECT_EQ(std::abs(hm::sin_q15(d)), std::abs(hm::cos_q15(d))) << d;
    EXPECT_LE(std::abs(std::abs(hm::sin_q15(d)) - 23170), 1) << d;
  }
}

// ---------------------------------------------------------------- atan2

/// |result - atan2(y, x)| in bam, taking the wrap at 0 / 65536 into account.
double atan2_error_bam(int32_t y, int32_t x) {
  const double ref = std::atan2(static_cast<double>(y), static_cast<double>(x)) * kBamPerRad;
  double d = std::fmod(static_cast<double>(hm::atan2_bam(y, x)) - ref, 65536.0);
  if (d > 32768.0) d -= 65536.0;
  if (d < -32768.0) d += 65536.0;
  return std::fabs(d);
}

std::vector<int32_t> interesting_values() {
  std::vector<int32_t> v = {0,
                            1,
                            -1,
                            2,
                            -2,
                            3,
                            -3,
                            7,
                            -7,
                            100,
                            -100,
                            1000,
                            -1000,
                            46341,
                            -46341,
                            INT32_MAX,
                            INT32_MIN,
                            INT32_MAX - 1,
                            INT32_MIN + 1};
  for (int k = 1; k < 31; ++k) {
    const int32_t p = int32_t{1} << k;
    for (int32_t d : {-1, 0, 1}) {
      v.push_back(p + d);
      v.push_back(-(p + d));
    }
  }
  std::mt19937 rng(12345);
  for (int k = 0; k < 60; ++k) {
    const int bits = 1 + k % 31;
    std::uniform_int_distribution<int32_t> dist(-(int32_t{1} << (bits - 1)) + 1,
                                                (int32_t{1} << (bits - 1)));
    v.push_back(dist(rng));
  }
  return v;
}

TEST(Fixed, Atan2DenseGridWithinOneBam) {
  double worst = 0.0;
  int32_t wy = 0;
  int32_t wx = 0;
  auto check = [&](int32_t y, int32_t x) {
    if (x == 0 && y == 0) return;
    const double e = atan2_error_bam(y, x);
    if (e > worst) {
      worst = e;
      wy = y;
      wx = x;
    }
  };
  // Every pair in a small square (all quadrants, axes, every small ratio).
  for (int32_t y = -200; y <= 200; ++y)
    for (int32_t x = -200; x <= 200; ++x) check(y, x);
  // All pairs of interesting values (extremes, powers of two and neighbours, random magnitudes).
  const std::vector<int32_t> vals = interesting_values();
  for (int32_t y : vals)
    for (int32_t x : vals) check(y, x);
  // Every one of the 65536 directions, at several radii (rounded to integer points).
  for (double r : {1.0e3, 3.0e4, 7.0e5, 2.1e9}) {
    for (uint32_t a = 0; a < 65536u; ++a) {
      const double rad = static_cast<double>(a) / kBamPerRad;
      check(static_cast<int32_t>(std::lround(r * std::sin(rad))),
            static_cast<int32_t>(std::lround(r * std::cos(rad))));
    }
  }
  // Random pairs over the whole range.
  std::mt19937 rng(777);
  std::uniform_int_distribution<int32_t> any(INT32_MIN, INT32_MAX);
  for (int i = 0; i < 200000; ++i) check(any(rng), any(rng));
  std::printf("atan2_bam worst |err| = %.4f bam at y=%ld x=%ld\n", worst, static_cast<long>(wy),
              static_cast<long>(wx));
  EXPECT_LE(worst, 1.0);
}

TEST(Fixed, Atan2AxesDiagonalsAndOrigin) {
  EXPECT_EQ(hm::atan2_bam(0, 0), 0);
  for (int32_t m : {1, 2, 1000, INT32_MAX}) {
    EXPECT_EQ(hm::atan2_bam(0, m), 0) << m;
    EXPECT_EQ(hm::atan2_bam(m, 0), 16384) << m;
    EXPECT_EQ(hm::atan2_bam(0, -m), 32768) << m;
    EXPECT_EQ(hm::atan2_bam(-m, 0), 49152) << m;
    EXPECT_EQ(hm::atan2_bam(m, m), 8192) << m;
    EXPECT_EQ(hm::atan2_bam(m, -m), 24576) << m;
    EXPECT_EQ(hm::atan2_bam(-m, -m), 40960) << m;
    EXPECT_EQ(hm::atan2_bam(-m, m), 57344) << m;
  }
  EXPECT_EQ(hm::atan2_bam(0, INT32_MIN), 32768);
  EXPECT_EQ(hm::atan2_bam(INT32_MIN, 0), 49152);
  EXPECT_EQ(hm::atan2_bam(INT32_MIN, INT32_MIN), 40960);
}

TEST(Fixed, Atan2InvertsSinCos) {
  // atan2(sin a, cos a) recovers a to within the combined error of both (2 bam).
  for (uint32_t a = 0; a < 65536u; ++a) {
    const auto b = static_cast<hm::bam16_t>(a);
    const int16_t d = hm::bam_diff(hm::atan2_bam(hm::sin_q15(b), hm::cos_q15(b)), b);
    ASSERT_LE(std::abs(d), 2) << a;
  }
}

// ---------------------------------------------------------------- isqrt

bool is_floor_sqrt(uint32_t v, uint16_t r) {
  const uint64_t r64 = r;
  return r64 * r64 <= v && (r64 + 1) * (r64 + 1) > v;
}

TEST(Fixed, IsqrtExhaustiveTo2Pow20) {
  for (uint32_t v = 0; v <= (1u << 20); ++v) ASSERT_TRUE(is_floor_sqrt(v, hm::isqrt_u32(v))) << v;
}

TEST(Fixed, IsqrtSquaresNeighboursAndRandom) {
  for (uint32_t k = 1; k <= 65535u; ++k) {
    const uint32_t sq = k * k;
    ASSERT_EQ(hm::isqrt_u32(sq), k);
    ASSERT_EQ(hm::isqrt_u32(sq - 1), k - 1);
    if (k < 65535u) {
      ASSERT_EQ(hm::isqrt_u32(sq + 1), k);
    }
  }
  EXPECT_EQ(hm::isqrt_u32(UINT32_MAX), 65535);
  EXPECT_EQ(hm::isqrt_u32(UINT32_MAX - 1), 65535);
  EXPECT_EQ(hm::isqrt_u32(0xFFFE0001u), 65535);  // 65535^2
  EXPECT_EQ(hm::isqrt_u32(0xFFFE0000u), 65534);
  EXPECT_EQ(hm::isqrt_u32(1u << 31), 46340);
  std::mt19937 rng(99);
  std::uniform_int_distribution<uint32_t> any(0, UINT32_MAX);
  for (int i = 0; i < 1000000; ++i) {
    const uint32_t v = any(rng);
    ASSERT_TRUE(is_floor_sqrt(v, hm::isqrt_u32(v))) << v;
    // Same value against the double reference (exact for 32-bit inputs).
    ASSERT_EQ(hm::isqrt_u32(v),
              static_cast<uint16_t>(std::floor(std::sqrt(static_cast<double>(v)))));
  }
}

// ---------------------------------------------------------------- rounding helpers

/// n / d rounded half away from zero, computed by truncating division plus a remainder test
/// (a different formulation from the implementation's), then saturated to int32_t.
int64_t ref_div_round(int64_t n, int64_t d) {
  int64_t q = n / d;
  const int64_t r = n % d;
  if (2 * std::llabs(r) >= std::llabs(d)) q += ((n < 0) != (d < 0)) ? -1 : 1;
  return q;
}
int32_t sat32(int64_t v) {
  return static_cast<int32_t>(std::max<int64_t>(INT32_MIN, std::min<int64_t>(INT32_MAX, v)));
}

TEST(Fixed, RoundShiftHandWorked) {
  struct Case {
    int32_t v;
    uint8_t shift;
    int32_t expected;
  };
  const Case cases[] = {
      {5, 1, 3},
      {-5, 1, -3},
      {4, 1, 2},
      {-3, 1, -2},
      {3, 2, 1},
      {-2, 2, -1},
      {1, 2, 0},
      {-1, 2, 0},
      {-1, 1, -1},
      {1, 1, 1},
      {0, 7, 0},
      {383, 8, 1},
      {384, 8, 2},
      {-384, 8, -2},
      {-383, 8, -1},
      {INT32_MIN, 0, INT32_MIN},
      {INT32_MAX, 0, INT32_MAX},
      {INT32_MIN, 31, -1},
      {INT32_MAX, 31, 1},
      {INT32_MIN, 1, -1073741824},
      {INT32_MAX, 1, 1073741824},
      {INT32_MIN, 30, -2},
      {INT32_MAX, 30, 2},
      {INT32_MIN + 1, 31, -1},
      {(1 << 29), 31, 0},
      {(1 << 30), 31, 1},
      {-(1 << 30), 31, -1},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(hm::round_shift_i32(c.v, c.shift), c.expected) << c.v << " >> " << int{c.shift};
  }
}

TEST(Fixed, RoundShiftRandomAgainstReference) {
  std::mt19937 rng(4242);
  std::uniform_int_distribution<int32_t> any(INT32_MIN, INT32_MAX);
  for (int i = 0; i < 300000; ++i) {
    const int32_t v = any(rng) >> (i % 32);
    for (uint8_t s = 0; s <= 31; ++s) {
      ASSERT_EQ(hm::round_shift_i32(v, s), ref_div_round(v, int64_t{1} << s)) << v << " " << int{s};
    }
  }
}

TEST(Fixed, RoundShiftRejectsLargeShift) {
  EXPECT_DEATH(hm::round_shift_i32(1, 32), "257");
}

TEST(Fixed, MulQ15EdgesAndRandom) {
  const int32_t as[] = {
      0,         1,      -1,      2,         -2,        32767,         -32768,        65535,
      65536,     -65536, 1 << 20, INT32_MAX, INT32_MIN, INT32_MAX - 1, INT32_MIN + 1, 123456789,
      -987654321};
  const int16_t bs[] = {0, 1, -1, 2, 16384, -16384, 32767, -32767, INT16_MIN, 12345, -23456};
  auto ref = [](int32_t a, int16_t b) { return sat32(ref_div_round(int64_t{a} * b, 32768)); };
  for (int32_t a : as)
    for (int16_t b : bs) EXPECT_EQ(hm::mul_q15(a, b), ref(a, b)) << a << " * " << b;
  EXPECT_EQ(hm::mul_q15(INT32_MIN, INT16_MIN), INT32_MAX);  // 2^31 saturates
  EXPECT_EQ(hm::mul_q15(INT32_MAX, INT16_MIN), -INT32_MAX);
  EXPECT_EQ(hm::mul_q15(INT32_MIN, 32767), -2147418112);
  EXPECT_EQ(hm::mul_q15(1, 16384), 1);    // 0.5 -> 1
  EXPECT_EQ(hm::mul_q15(-1, 16384), -1);  // -0.5 -> -1
  EXPECT_EQ(hm::mul_q15(1, 16383), 0);
  EXPECT_EQ(hm::mul_q15(3, 16384), 2);  // 1.5 -> 2
  EXPECT_EQ(hm::mul_q15(1000, -32768), -1000);
  std::mt19937 rng(31337);
  std::uniform_int_distribution<int32_t> any(INT32_MIN, INT32_MAX);
  std::uniform_int_distribution<int32_t> any16(INT16_MIN, INT16_MAX);
  for (int i = 0; i < 2000000; ++i) {
    const int32_t a = any(rng) >> (i % 32);
    const auto b = static_cast<int16_t>(any16(rng));
    ASSERT_EQ(hm::mul_q15(a, b), ref(a, b)) << a << " * " << b;
  }
}

TEST(Fixed, DivRoundEdgesAndRandom) {
  EXPECT_EQ(hm::div_round_i32(7, 2), 4);
  EXPECT_EQ(hm::div_round_i32(-7, 2), -4);
  EXPECT_EQ(hm::div_round_i32(5, -2), -3);
  EXPECT_EQ(hm::div_round_i32(-5, -2), 3);
  EXPECT_EQ(hm::div_round_i32(1, 3), 0);
  EXPECT_EQ(hm::div_round_i32(2, 3), 1);
  EXPECT_EQ(hm::div_round_i32(-2, 3), -1);
  EXPECT_EQ(hm::div_round_i32(0, -5), 0);
  EXPECT_EQ(hm::div_round_i32(INT32_MIN, 1), INT32_MIN);
  EXPECT_EQ(hm::div_round_i32(INT32_MIN, -1), INT32_MAX);  // 2^31 saturates
  EXPECT_EQ(hm::div_round_i32(INT32_MIN, 2), -1073741824);
  EXPECT_EQ(hm::div_round_i32(INT32_MIN, INT32_MIN), 1);
  EXPECT_EQ(hm::div_round_i32(INT32_MAX, INT32_MIN), -1);  // -0.99999 -> -1
  EXPECT_EQ(hm::div_round_i32(INT32_MIN, INT32_MAX), -1);
  EXPECT_EQ(hm::div_round_i32(INT32_MAX, 2), 1073741824);
  EXPECT_EQ(hm::div_round_i32(1, INT32_MIN), 0);
  EXPECT_EQ(hm::div_round_i32(1073741824, INT32_MIN), -1);  // -0.5 -> -1
  std::mt19937 rng(2718);
  std::uniform_int_distribution<int32_t> any(INT32_MIN, INT32_MAX);
  for (int i = 0; i < 1000000; ++i) {
    const int32_t n = any(rng) >> (i % 32);
    int32_t d = any(rng) >> ((i / 32) % 32);
    if (d == 0) d = 1;
    ASSERT_EQ(hm::div_round_i32(n, d), sat32(ref_div_round(n, d))) << n << " / " << d;
  }
}

TEST(Fixed, DivRoundRejectsZeroDenominator) {
  EXPECT_DEATH(hm::div_round_i32(1, 0), "258");
}

TEST(Fixed, MmQ8Conversions) {
  EXPECT_EQ(hm::mm_from_mm_q8(128), 1);
  EXPECT_EQ(hm::mm_from_mm_q8(127), 0);
  EXPECT_EQ(hm::mm_from_mm_q8(-128), -1);
  EXPECT_EQ(hm::mm_from_mm_q8(-129), -1);
  EXPECT_EQ(hm::mm_from_mm_q8(INT32_MIN), -8388608);
  EXPECT_EQ(hm::mm_from_mm_q8(INT32_MAX), 8388608);
  EXPECT_EQ(hm::mm_q8_from_mm(0), 0);
  EXPECT_EQ(hm::mm_q8_from_mm(-3), -768);
  EXPECT_EQ(hm::mm_q8_from_mm(8388607), 2147483392);
  EXPECT_EQ(hm::mm_q8_from_mm(8388608), INT32_MAX);
  EXPECT_EQ(hm::mm_q8_from_mm(-8388608), INT32_MIN);
  EXPECT_EQ(hm::mm_q8_from_mm(-8388609), INT32_MIN);
  EXPECT_EQ(hm::mm_q8_from_mm(INT32_MIN), INT32_MIN);
  EXPECT_EQ(hm::mm_q8_from_mm(INT32_MAX), INT32_MAX);
  for (int32_t mm = -100000; mm <= 100000; mm += 7) {
    ASSERT_EQ(hm::mm_q8_from_mm(mm), int64_t{mm} * 256);
    ASSERT_EQ(hm::mm_from_mm_q8(hm::mm_q8_from_mm(mm)), mm);
  }
}

// ---------------------------------------------------------------- binary angle helpers

TEST(Fixed, BamDiffAgainstModularReference) {
  for (uint32_t b : {0u, 1u, 16384u, 32767u, 32768u, 32769u, 65535u, 12345u}) {
    for (uint32_t a = 0; a < 65536u; ++a) {
      int64_t d = (static_cast<int64_t>(a) - b) % 65536;
      if (d < 0) d += 65536;
      if (d >= 32768) d -= 65536;
      ASSERT_EQ(hm::bam_diff(static_cast<hm::bam16_t>(a), static_cast<hm::bam16_t>(b)), d)
          << a << " " << b;
    }
  }
  static_assert(hm::bam_diff(0, 32768u) == -32768, "half turn is negative");
  static_assert(hm::bam_diff(1, 65535u) == 2, "wraps");
}

TEST(Fixed, BamFromDegAgainstDoubleReference) {
  auto ref = [](int64_t deg) {
    int64_t d = deg % 360;
    if (d < 0) d += 360;
    return static_cast<hm::bam16_t>(std::llround(static_cast<double>(d) * 65536.0 / 360.0) % 65536);
  };
  for (int32_t deg = -1000; deg <= 1000; ++deg) ASSERT_EQ(hm::bam_from_deg(deg), ref(deg)) << deg;
  for (int32_t deg : {INT32_MIN, INT32_MIN + 1, INT32_MAX, INT32_MAX - 1})
    EXPECT_EQ(hm::bam_from_deg(deg), ref(deg)) << deg;
  static_assert(hm::bam_from_deg(90) == 16384, "quarter turn");
  static_assert(hm::bam_from_deg(-90) == 49152, "negative wraps");
}

}  // namespace
