/// @file
/// The small part of the C++ library the firmware needs, written for a target that has none:
/// a fixed-capacity array, min/max/clamp/abs and saturating integer arithmetic.
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace hm {

/// Fixed-capacity array owned by value (no heap); N is part of the type.
template <typename T, size_t N>
struct Array {
  static_assert(N > 0, "Array needs at least one element");
  T data_[N];

  /// Number of elements, N.
  static constexpr size_t size() { return N; }
  T& operator[](size_t i) { return data_[i]; }
  constexpr const T& operator[](size_t i) const { return data_[i]; }
  T* begin() { return data_; }
  T* end() { return data_ + N; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + N; }
};

/// Smaller of @p a and @p b (a when equal).
template <typename T>
constexpr T min_of(T a, T b) {
  return b < a ? b : a;
}
/// Larger of @p a and @p b (a when equal).
template <typename T>
constexpr T max_of(T a, T b) {
  return a < b ? b : a;
}
/// @p v limited to [lo, hi]; requires lo <= hi.
template <typename T>
constexpr T clamp(T v, T lo, T hi) {
  return v < lo ? lo : (hi < v ? hi : v);
}
/// |v| for any int32_t; |INT32_MIN| saturates to INT32_MAX (no signed overflow on any input).
constexpr int32_t abs32(int32_t v) {
  return v >= 0 ? v : (v == INT32_MIN ? INT32_MAX : -v);
}

/// a + b limited to [0, ceiling]. Used for bounded certainty counts.
constexpr uint8_t sat_add_u8(uint8_t a, uint8_t b, uint8_t ceiling = 255) {
  return static_cast<uint8_t>(static_cast<uint16_t>(a) + b > ceiling ? ceiling : a + b);
}
/// a - b limited below at @p floor (default 0).
constexpr uint8_t sat_sub_u8(uint8_t a, uint8_t b, uint8_t floor = 0) {
  return static_cast<uint8_t>(static_cast<int16_t>(a) - b < floor ? floor : a - b);
}
/// a + b limited to the int16_t range.
constexpr int16_t sat_add_i16(int16_t a, int16_t b) {
  return static_cast<int16_t>(clamp<int32_t>(static_cast<int32_t>(a) + b, INT16_MIN, INT16_MAX));
}
/// a - b limited to the int16_t range.
constexpr int16_t sat_sub_i16(int16_t a, int16_t b) {
  return static_cast<int16_t>(clamp<int32_t>(static_cast<int32_t>(a) - b, INT16_MIN, INT16_MAX));
}
/// a + b limited to the int32_t range (no signed overflow, hence no UB, on any input).
constexpr int32_t sat_add_i32(int32_t a, int32_t b) {
  return (b > 0 && a > INT32_MAX - b)   ? INT32_MAX
         : (b < 0 && a < INT32_MIN - b) ? INT32_MIN
                                        : a + b;
}
/// a - b limited to the int32_t range (no signed overflow on any input).
constexpr int32_t sat_sub_i32(int32_t a, int32_t b) {
  return (b < 0 && a > INT32_MAX + b)   ? INT32_MAX
         : (b > 0 && a < INT32_MIN + b) ? INT32_MIN
                                        : a - b;
}
/// v + 1 limited to @p ceiling.
constexpr uint8_t sat_inc_u8(uint8_t v, uint8_t ceiling = 255) {
  return v >= ceiling ? ceiling : static_cast<uint8_t>(v + 1);
}
/// v - 1 limited to 0.
constexpr uint8_t sat_dec_u8(uint8_t v) {
  return v == 0 ? 0 : static_cast<uint8_t>(v - 1);
}

}  // namespace hm
