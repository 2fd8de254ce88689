// Tests of hm/core/util.hpp: saturating helpers at both bounds (exhaustive for 8-bit operands,
// edges plus random for wider ones) against plain wide-integer references.
#include "hm/core/util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>

namespace {

TEST(Util, SatAddU8Exhaustive) {
  for (int ceiling : {255, 254, 100, 15, 1, 0}) {
    for (int a = 0; a < 256; ++a) {
      for (int b = 0; b < 256; ++b) {
        const int expected = std::min(a + b, ceiling);
        ASSERT_EQ(hm::sat_add_u8(static_cast<uint8_t>(a), static_cast<uint8_t>(b),
                                 static_cast<uint8_t>(ceiling)),
                  expected)
            << a << " + " << b << " ceiling " << ceiling;
      }
    }
  }
  EXPECT_EQ(hm::sat_add_u8(255, 255), 255);
  EXPECT_EQ(hm::sat_add_u8(14, 3, 15), 15);
  static_assert(hm::sat_add_u8(200, 100) == 255, "default ceiling is 255");
}

TEST(Util, SatSubU8Exhaustive) {
  for (int floor : {0, 1, 10, 254, 255}) {
    for (int a = 0; a < 256; ++a) {
      for (int b = 0; b < 256; ++b) {
        const int expected = std::max(a - b, floor);
        ASSERT_EQ(hm::sat_sub_u8(static_cast<uint8_t>(a), static_cast<uint8_t>(b),
                                 static_cast<uint8_t>(floor)),
                  expected)
            << a << " - " << b << " floor " << floor;
      }
    }
  }
  static_assert(hm::sat_sub_u8(3, 200) == 0, "default floor is 0");
}

TEST(Util, SatIncDecU8Exhaustive) {
  for (int ceiling = 0; ceiling < 256; ++ceiling) {
    for (int v = 0; v < 256; ++v) {
      ASSERT_EQ(hm::sat_inc_u8(static_cast<uint8_t>(v), static_cast<uint8_t>(ceiling)),
                v >= ceiling ? ceiling : v + 1);
    }
  }
  for (int v = 0; v < 256; ++v) {
    ASSERT_EQ(hm::sat_inc_u8(static_cast<uint8_t>(v)), std::min(v + 1, 255));
    ASSERT_EQ(hm::sat_dec_u8(static_cast<uint8_t>(v)), std::max(v - 1, 0));
  }
}

TEST(Util, SatAddSubI16AgainstWideReference) {
  auto clamp16 = [](int32_t v) { return std::clamp<int32_t>(v, INT16_MIN, INT16_MAX); };
  const int32_t edges[] = {INT16_MIN, INT16_MIN + 1, -1, 0, 1, INT16_MAX - 1, INT16_MAX};
  // Every a against the edge values, both orders.
  for (int32_t a = INT16_MIN; a <= INT16_MAX; ++a) {
    for (int32_t e : edges) {
      const auto a16 = static_cast<int16_t>(a);
      const auto e16 = static_cast<int16_t>(e);
      ASSERT_EQ(hm::sat_add_i16(a16, e16), clamp16(a + e)) << a << " + " << e;
      ASSERT_EQ(hm::sat_add_i16(e16, a16), clamp16(e + a)) << e << " + " << a;
      ASSERT_EQ(hm::sat_sub_i16(a16, e16), clamp16(a - e)) << a << " - " << e;
      ASSERT_EQ(hm::sat_sub_i16(e16, a16), clamp16(e - a)) << e << " - " << a;
    }
  }
  std::mt19937 rng(5);
  std::uniform_int_distribution<int32_t> any(INT16_MIN, INT16_MAX);
  for (int i = 0; i < 1000000; ++i) {
    const int32_t a = any(rng);
    const int32_t b = any(rng);
    ASSERT_EQ(hm::sat_add_i16(static_cast<int16_t>(a), static_cast<int16_t>(b)), clamp16(a + b));
    ASSERT_EQ(hm::sat_sub_i16(static_cast<int16_t>(a), static_cast<int16_t>(b)), clamp16(a - b));
  }
}

TEST(Util, SatAddI32AgainstWideReference) {
  auto ref = [](int32_t a, int32_t b) {
    return static_cast<int32_t>(std::clamp<int64_t>(int64_t{a} + b, INT32_MIN, INT32_MAX));
  };
  const int32_t edges[] = {INT32_MIN, INT32_MIN + 1, -2, -1, 0, 1, 2, INT32_MAX - 1, INT32_MAX};
  for (int32_t a : edges)
    for (int32_t b : edges) EXPECT_EQ(hm::sat_add_i32(a, b), ref(a, b)) << a << " + " << b;
  std::mt19937 rng(6);
  std::uniform_int_distribution<int32_t> any(INT32_MIN, INT32_MAX);
  for (int i = 0; i < 1000000; ++i) {
    const int32_t a = any(rng);
    const int32_t b = any(rng) >> (i % 32);
    ASSERT_EQ(hm::sat_add_i32(a, b), ref(a, b)) << a << " + " << b;
  }
}

TEST(Util, MinMaxClampAbs) {
  static_assert(hm::min_of(3, 5) == 3 && hm::min_of(5, 3) == 3, "min");
  static_assert(hm::max_of(3, 5) == 5 && hm::max_of(5, 3) == 5, "max");
  static_assert(hm::clamp(7, 0, 5) == 5 && hm::clamp(-7, 0, 5) == 0 && hm::clamp(3, 0, 5) == 3,
                "clamp");
  EXPECT_EQ(hm::clamp<int32_t>(INT32_MIN, INT32_MIN, INT32_MAX), INT32_MIN);
  EXPECT_EQ(hm::clamp<int32_t>(INT32_MAX, INT32_MIN, 0), 0);
  EXPECT_EQ(hm::abs32(INT16_MIN), 32768);
  EXPECT_EQ(hm::abs32(INT32_MIN + 1), INT32_MAX);
  EXPECT_EQ(hm::abs32(INT32_MAX), INT32_MAX);
  EXPECT_EQ(hm::abs32(-1), 1);
  EXPECT_EQ(hm::abs32(0), 0);
}

TEST(Util, ArrayHoldsNByValue) {
  hm::Array<int16_t, 4> a{{1, 2, 3, 4}};
  static_assert(hm::Array<int16_t, 4>::size() == 4, "size is N");
  static_assert(sizeof(hm::Array<uint8_t, 7>) == 7, "no overhead");
  int sum = 0;
  for (int16_t v : a) sum += v;
  EXPECT_EQ(sum, 10);
  a[2] = 30;
  const hm::Array<int16_t, 4>& c = a;
  EXPECT_EQ(c[2], 30);
  EXPECT_EQ(c.end() - c.begin(), 4);
}

}  // namespace

TEST(UtilI32, Abs32AndSatSubAtBounds) {
  EXPECT_EQ(hm::abs32(INT32_MIN), INT32_MAX);
  EXPECT_EQ(hm::abs32(INT32_MIN + 1), INT32_MAX);
  EXPECT_EQ(hm::abs32(-5), 5);
  EXPECT_EQ(hm::abs32(7), 7);
  EXPECT_EQ(hm::sat_sub_i32(INT32_MIN, 1), INT32_MIN);
  EXPECT_EQ(hm::sat_sub_i32(INT32_MAX, -1), INT32_MAX);
  EXPECT_EQ(hm::sat_sub_i32(0, INT32_MIN), INT32_MAX);
  const int32_t samples[] = {INT32_MIN, INT32_MIN + 1, -65536,        -1,       0,
                             1,         65535,         INT32_MAX - 1, INT32_MAX};
  for (int32_t a : samples) {
    for (int32_t b : samples) {
      const int64_t ref = static_cast<int64_t>(a) - b;
      const int64_t clamped = ref > INT32_MAX ? INT32_MAX : (ref < INT32_MIN ? INT32_MIN : ref);
      EXPECT_EQ(hm::sat_sub_i32(a, b), clamped) << a << " - " << b;
    }
  }
}
