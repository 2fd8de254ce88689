/// @file
/// Cycle counts of the fixed-point functions on the ATmega2560, run in simavr: Timer1 counts CPU
/// cycles (no prescaler) around each call; the cost of an empty measurement is subtracted. Prints
/// "HM-CYCLES <function> min=<n> avg=<n> max=<n>" per function (avg over kCalls inputs), the
/// call and return included.
#include "avr_uart.hpp"
#include "hm/core/assert.hpp"
#include "hm/core/fixed.hpp"

namespace {

constexpr uint16_t kCalls = 256;

volatile int32_t g_sink;

uint32_t g_rng = 0x2468ACE1u;
uint32_t next_u32() {
  g_rng ^= g_rng << 13;
  g_rng ^= g_rng >> 17;
  g_rng ^= g_rng << 5;
  return g_rng;
}
/// Random magnitude (0..31 bits) and sign, as in trace_replay.cpp.
int32_t next_spread_i32() {
  const uint32_t bits = next_u32();  // one call per statement: operand order is unspecified
  const uint32_t m = (bits & 0x7FFFFFFFu) >> (next_u32() & 31u);
  return (next_u32() & 1u) ? static_cast<int32_t>(0u - m) : static_cast<int32_t>(m);
}

void write_str(const char* s) {
  size_t n = 0;
  while (s[n] != '\0') ++n;
  hm_avr_test::uart_write(s, n);
}

void write_u32(uint32_t v) {
  char buf[11];
  uint8_t i = sizeof(buf);
  buf[--i] = '\0';
  do {
    buf[--i] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0);
  write_str(buf + i);
}

struct Stats {
  uint16_t min = 0xFFFF;
  uint16_t max = 0;
  uint32_t sum = 0;
  void add(uint16_t c) {
    if (c < min) min = c;
    if (c > max) max = c;
    sum += c;
  }
};

uint16_t g_overhead;

/// Cycles of one evaluation of @p body (a lambda doing one call), minus the measuring overhead.
template <typename F>
uint16_t measure(F body) {
  const uint8_t sreg = SREG;
  cli();
  const uint16_t t0 = TCNT1;
  body();
  const uint16_t t1 = TCNT1;
  SREG = sreg;
  return static_cast<uint16_t>(t1 - t0 - g_overhead);
}

template <typename F>
void report(const char* name, F one_call) {
  Stats s;
  for (uint16_t i = 0; i < kCalls; ++i) s.add(one_call());
  write_str("HM-CYCLES ");
  write_str(name);
  write_str(" min=");
  write_u32(s.min);
  write_str(" avg=");
  write_u32(s.sum / kCalls);
  write_str(" max=");
  write_u32(s.max);
  write_str("\n");
}

}  // namespace

namespace hm {
[[noreturn]] void assert_failed(uint16_t) {
  write_str("HM-CYCLES assert\n");
  hm_avr_test::stop();
}
}  // namespace hm

int main() {
  hm_avr_test::uart_init();
  TCCR1A = 0;
  TCCR1B = _BV(CS10);  // clk/1: TCNT1 counts CPU cycles
  g_overhead = 0;
  g_overhead = measure([] {});
  report("sin_q15", [] {
    const hm::bam16_t a = static_cast<hm::bam16_t>(next_u32());
    return measure([a] { g_sink = hm::sin_q15(a); });
  });
  report("cos_q15", [] {
    const hm::bam16_t a = static_cast<hm::bam16_t>(next_u32());
    return measure([a] { g_sink = hm::cos_q15(a); });
  });
  report("atan2_bam", [] {
    const int32_t y = next_spread_i32();
    const int32_t x = next_spread_i32();
    return measure([y, x] { g_sink = hm::atan2_bam(y, x); });
  });
  report("atan2_bam_16bit", [] {  // |y|, |x| < 2^15: no normalising shifts
    const int32_t y = static_cast<int16_t>(next_u32());
    const int32_t x = static_cast<int16_t>(next_u32());
    return measure([y, x] { g_sink = hm::atan2_bam(y, x); });
  });
  report("isqrt_u32", [] {
    const uint32_t v = next_u32();
    return measure([v] { g_sink = hm::isqrt_u32(v); });
  });
  report("mul_q15", [] {
    const int32_t a = next_spread_i32();
    const int16_t b = static_cast<int16_t>(next_u32());
    return measure([a, b] { g_sink = hm::mul_q15(a, b); });
  });
  report("round_shift_i32", [] {
    const int32_t v = next_spread_i32();
    const uint8_t s = static_cast<uint8_t>(next_u32() & 31u);
    return measure([v, s] { g_sink = hm::round_shift_i32(v, s); });
  });
  report("round_shift_i32_by8", [] {  // the Q8 mm -> mm case
    const int32_t v = next_spread_i32();
    return measure([v] { g_sink = hm::round_shift_i32(v, 8); });
  });
  report("div_round_i32", [] {
    const int32_t n = next_spread_i32();
    int32_t d = next_spread_i32();
    if (d == 0) d = 1;
    return measure([n, d] { g_sink = hm::div_round_i32(n, d); });
  });
  write_str("HM-CYCLES end\n");
  hm_avr_test::stop();
}
