/// @file
/// The trace replay behind the cross-target determinism test (tests/target/README.md). Each stage
/// drives one part of the firmware core with a pseudo-random but fully deterministic input and
/// hashes every output, byte by byte in little-endian order, so any difference in a single bit on
/// any target changes that stage's line. To add a stage (e.g. a sonar trace through the grid),
/// write a function `void stage_xxx(Fnv64& h)` and list it in kStages.
#include "trace_replay.hpp"

#include "hm/core/fixed.hpp"

namespace {

/// FNV-1a, 64-bit, over bytes fed in an explicit order.
struct Fnv64 {
  uint64_t h_ = 0xCBF29CE484222325ull;

  void add_u8(uint8_t b) {
    h_ ^= b;
    h_ *= 0x00000100000001B3ull;
  }
  void add_u16(uint16_t v) {
    add_u8(static_cast<uint8_t>(v));
    add_u8(static_cast<uint8_t>(v >> 8));
  }
  void add_u32(uint32_t v) {
    add_u16(static_cast<uint16_t>(v));
    add_u16(static_cast<uint16_t>(v >> 16));
  }
  void add_i16(int16_t v) { add_u16(static_cast<uint16_t>(v)); }
  void add_i32(int32_t v) { add_u32(static_cast<uint32_t>(v)); }
};

/// xorshift32: the same sequence on every target (pure 32-bit unsigned arithmetic).
struct Rng {
  uint32_t s_;

  uint32_t next_u32() {
    s_ ^= s_ << 13;
    s_ ^= s_ >> 17;
    s_ ^= s_ << 5;
    return s_;
  }
  uint16_t next_u16() { return static_cast<uint16_t>(next_u32() >> 16); }
  /// A signed value whose magnitude has 0..31 random bits, so small, medium and extreme inputs
  /// all occur. Built from unsigned arithmetic only (no overflow).
  int32_t next_spread_i32() {
    const uint32_t v = next_u32();
    const uint8_t drop = static_cast<uint8_t>(next_u32() & 31u);
    const uint32_t m = (v & 0x7FFFFFFFu) >> drop;
    return (next_u32() & 1u) ? static_cast<int32_t>(0u - m) : static_cast<int32_t>(m);
  }
};

constexpr int32_t kExtremes[] = {0,    1, -1, INT32_MAX, INT32_MIN, INT32_MAX - 1, INT32_MIN + 1,
                                 46341};

void stage_sin_cos(Fnv64& h) {
  Rng rng{0x12345678u};
  for (uint16_t i = 0; i < 2048; ++i) {
    const hm::bam16_t a = rng.next_u16();
    h.add_i16(hm::sin_q15(a));
    h.add_i16(hm::cos_q15(a));
  }
  for (uint32_t a = 0; a < 65536u; a += 4096u) h.add_i16(hm::sin_q15(static_cast<hm::bam16_t>(a)));
}

void stage_atan2(Fnv64& h) {
  Rng rng{0x9E3779B9u};
  for (uint16_t i = 0; i < 1024; ++i) {
    const int32_t y = rng.next_spread_i32();
    const int32_t x = rng.next_spread_i32();
    h.add_u16(hm::atan2_bam(y, x));
  }
  for (int32_t y : kExtremes)
    for (int32_t x : kExtremes) h.add_u16(hm::atan2_bam(y, x));
}

void stage_isqrt(Fnv64& h) {
  Rng rng{0xC0FFEE01u};
  for (uint16_t i = 0; i < 1024; ++i) {
    const uint32_t bits = rng.next_u32();  // one call per statement: operand order is unspecified
    const uint32_t v = bits >> (rng.next_u32() & 31u);
    h.add_u16(hm::isqrt_u32(v));
  }
  h.add_u16(hm::isqrt_u32(UINT32_MAX));
  h.add_u16(hm::isqrt_u32(0));
}

void stage_mul_q15(Fnv64& h) {
  Rng rng{0x0BADF00Du};
  for (uint16_t i = 0; i < 1024; ++i) {
    const int32_t a = rng.next_spread_i32();
    const int16_t b = static_cast<int16_t>(rng.next_u16());
    h.add_i32(hm::mul_q15(a, b));
  }
  for (int32_t a : kExtremes) {
    h.add_i32(hm::mul_q15(a, INT16_MIN));
    h.add_i32(hm::mul_q15(a, INT16_MAX));
  }
}

void stage_rounding(Fnv64& h) {
  Rng rng{0x5EED5EEDu};
  for (uint16_t i = 0; i < 1024; ++i) {
    const int32_t v = rng.next_spread_i32();
    int32_t d = rng.next_spread_i32();
    if (d == 0) d = 1;
    h.add_i32(hm::round_shift_i32(v, static_cast<uint8_t>(rng.next_u32() & 31u)));
    h.add_i32(hm::div_round_i32(v, d));
    h.add_i32(hm::mm_q8_from_mm(v));
    h.add_i32(hm::mm_from_mm_q8(v));
  }
  for (int32_t v : kExtremes) {
    h.add_i32(hm::div_round_i32(v, -1));
    h.add_i32(hm::round_shift_i32(v, 31));
  }
}

/// A toy dead-reckoning loop in the firmware's formats (Q8 mm position, bam heading): the
/// fixed-point functions chained the way kinematics and the grid use them.
void stage_odometry(Fnv64& h) {
  Rng rng{0x0D0D0D0Du};
  int32_t x_mm_q8 = 0;
  int32_t y_mm_q8 = 0;
  hm::bam16_t heading_bam = 0;
  for (uint16_t i = 0; i < 1024; ++i) {
    const int32_t step_mm_q8 = static_cast<int32_t>(rng.next_u32() & 0x1FFFu);  // < 32 mm
    heading_bam = static_cast<hm::bam16_t>(heading_bam + (rng.next_u16() >> 6) - 512u);
    x_mm_q8 += hm::mul_q15(step_mm_q8, hm::cos_q15(heading_bam));
    y_mm_q8 += hm::mul_q15(step_mm_q8, hm::sin_q15(heading_bam));
    const int32_t x_mm = hm::mm_from_mm_q8(x_mm_q8);
    const int32_t y_mm = hm::mm_from_mm_q8(y_mm_q8);
    const uint32_t r2 = static_cast<uint32_t>(x_mm * x_mm) + static_cast<uint32_t>(y_mm * y_mm);
    h.add_i32(x_mm_q8);
    h.add_i32(y_mm_q8);
    h.add_u16(hm::atan2_bam(y_mm, x_mm));
    h.add_u16(hm::isqrt_u32(r2));
  }
}

struct Stage {
  const char* name;
  void (*run)(Fnv64& h);
};

const Stage kStages[] = {
    {"sin_cos", stage_sin_cos}, {"atan2", stage_atan2},       {"isqrt", stage_isqrt},
    {"mul_q15", stage_mul_q15}, {"rounding", stage_rounding}, {"odometry", stage_odometry},
};

void write_str(const char* s) {
  size_t n = 0;
  while (s[n] != '\0') ++n;
  hm_target_write(s, n);
}

/// One result line: "HM-TRACE <name> <16 lower-case hex digits>\n".
void write_line(const char* name, uint64_t hash) {
  char hex[18];
  for (uint8_t i = 0; i < 16; ++i) {
    const uint8_t nibble = static_cast<uint8_t>((hash >> (60u - 4u * i)) & 0xFu);
    hex[i] = static_cast<char>(nibble < 10 ? '0' + nibble : 'a' + nibble - 10);
  }
  hex[16] = '\n';
  hex[17] = '\0';
  write_str("HM-TRACE ");
  write_str(name);
  write_str(" ");
  write_str(hex);
}

}  // namespace

int hm_trace_replay_main() {
  Fnv64 total;
  for (const Stage& s : kStages) {
    Fnv64 h;
    s.run(h);
    write_line(s.name, h.h_);
    for (uint8_t i = 0; i < 8; ++i) total.add_u8(static_cast<uint8_t>(h.h_ >> (8u * i)));
  }
  write_line("total", total.h_);
  write_str("HM-TRACE end\n");
  return 0;
}
