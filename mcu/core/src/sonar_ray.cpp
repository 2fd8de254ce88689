/// @file
/// HIMM sonar update and the nibble-stepping Bresenham walker (contracts in
/// hm/core/sonar_ray.hpp; the cycle budget and the loop design are explained at the end).
#include "hm/core/sonar_ray.hpp"

#include "grid_tables.hpp"

#if defined(__AVR__)
// The ray loop is the hot path of the firmware: -O2 here (the rest of the image stays -Os).
#pragma GCC optimize("O2")
#endif

namespace hm {
namespace {

/// Pass-through tables: lo[b] = b with its low nibble decremented, hi[b] the same for the high
/// nibble. 512-aligned so that the AVR loop selects the table by the low bit of ZH.
struct DecTables {
  grid_detail::ByteTable lo;
  grid_detail::ByteTable hi;
};
constexpr DecTables make_dec_tables() {
  return DecTables{grid_detail::make_dec_table(false), grid_detail::make_dec_table(true)};
}
const DecTables kDec HM_GRID_FLASH __attribute__((aligned(512))) = make_dec_tables();

constexpr uint32_t kRelMaxMm = kRayRelMaxMm;
constexpr grid_detail::DivMagic kCellMagic = grid_detail::find_div_magic(kGridCellMm, kRelMaxMm);
static_assert(kCellMagic.s != 0, "no exact 16-bit reciprocal for this cell size");

/// floor(u / kGridCellMm) for 0 <= u <= kRelMaxMm, exact (tests/grid checks every u).
inline uint16_t cell_div(uint16_t u) {
#if defined(__AVR__)
  // High word of the 16 x 16 product from four MULs (no libgcc call).
  uint16_t hi;
  uint8_t mid, z;
  asm("clr %[z]            \n\t"
      "mul %A[u], %A[m]    \n\t"
      "mov %[mid], r1      \n\t"
      "mul %B[u], %B[m]    \n\t"
      "movw %A[hi], r0     \n\t"
      "mul %B[u], %A[m]    \n\t"
      "add %[mid], r0      \n\t"
      "adc %A[hi], r1      \n\t"
      "adc %B[hi], %[z]    \n\t"
      "mul %A[u], %B[m]    \n\t"
      "add %[mid], r0      \n\t"
      "adc %A[hi], r1      \n\t"
      "adc %B[hi], %[z]    \n\t"
      "clr r1              \n\t"
      : [hi] "=&w"(hi), [mid] "=&r"(mid), [z] "=&r"(z)
      : [u] "r"(u), [m] "r"(kCellMagic.m));
#else
  const uint16_t hi = static_cast<uint16_t>((static_cast<uint32_t>(u) * kCellMagic.m) >> 16);
#endif
  return static_cast<uint16_t>(hi >> (kCellMagic.s - 16u));
}

/// mul_q15_i16 (round(a * b / 2^15), halves up) with the AVR's fractional multiplier: the
/// exact 32-bit (a * b) << 1 from four FMUL* (Atmel AVR201 scheme), then + 2^15 and the high
/// word. Same bits as the portable expression for every input but (-32768, -32768).
inline int16_t q15_mul(int16_t a, int16_t b) {
#if defined(__AVR__)
  uint32_t p;
  uint8_t z;
  asm("clr %[z]             \n\t"
      "fmuls %B[a], %B[b]   \n\t"
      "movw %C[p], r0       \n\t"
      "fmul %A[a], %A[b]    \n\t"
      "adc %C[p], %[z]      \n\t"
      "movw %A[p], r0       \n\t"
      "fmulsu %B[a], %A[b]  \n\t"
      "sbc %D[p], %[z]      \n\t"
      "add %B[p], r0        \n\t"
      "adc %C[p], r1        \n\t"
      "adc %D[p], %[z]      \n\t"
      "fmulsu %B[b], %A[a]  \n\t"
      "sbc %D[p], %[z]      \n\t"
      "add %B[p], r0        \n\t"
      "adc %C[p], r1        \n\t"
      "adc %D[p], %[z]      \n\t"
      "clr r1               \n\t"
      : [p] "=&r"(p), [z] "=&r"(z)
      : [a] "a"(a), [b] "a"(b));
  return static_cast<int16_t>((p + 0x8000u) >> 16);
#else
  return mul_q15_i16(a, b);
#endif
}

/// a + b limited to [-32767, 32767] (a unit-vector component in Q15).
inline int16_t clamp_q15(int16_t a, int16_t b) {
  const int32_t v = static_cast<int32_t>(a) + b;
  return static_cast<int16_t>(v > 32767 ? 32767 : (v < -32767 ? -32767 : v));
}

/// Walk state.
struct Walk {
  uint8_t* p;   // byte holding the next cell
  uint8_t odd;  // 1: the next cell is the high nibble
  uint8_t r;    // Bresenham remainder (see the end of the file)
  uint8_t d_major;
  uint8_t d_minor;
  uint8_t minor_left;   // minor steps until the next minor event (wrap or exit)
  uint8_t minor_after;  // minor steps from the wrap to the exit
  bool minor_exit;      // the next minor event leaves the window
  int16_t minor_bytes;  // x-major: pointer step of a minor step (+-stride)
  int16_t major_bytes;  // y-major: pointer step of a major step (+-stride)
  int16_t minor_wrap;   // pointer correction at a minor wrap
  uint8_t dec_stop;     // 1: a clearing stop cell takes its decrement (echo rays), 0: left alone
};

// The four loops below decrement up to n (>= 1) cells and return how many they did NOT walk.
// They stop early right after the minor step that brings minor_left to 0 (the caller handles
// the wrap or the exit), and at a cell at or above the clearing stop (himm_stops_clear), which
// they decrement when dec_stop is set (an echo's ray) and leave alone otherwise (no echo): then
// minor_left = 0 and minor_exit = true, so the caller ends the ray as if it had left the window.
// x-major: a major step moves one nibble, a minor step one row; y-major: the other way round (the
// _fwd/_back suffix is always the x direction). On the AVR they are hand-scheduled (14-16 cycles
// per cell, +5-7 per minor step); elsewhere plain C with the same contract.

/// Ends the walk at a clearing stop: the caller sees a window exit.
inline uint8_t stop_walk(Walk& w, uint8_t n) {
  w.minor_left = 0;
  w.minor_exit = true;
  return n;
}

#if defined(__AVR__)

// Clearing-stop test of the cell just loaded into ZL, before its table lookup and store (two
// cycles when it does not stop). Low nibble: CPI's half-carry is the borrow of (ZL & 15) - code,
// so H clear means code >= stop. High nibble: a plain unsigned compare of the byte with stop << 4.
#if HM_CFG_GRID_CLEAR_STOP
#define HM_RAY_STOP_LO "cpi %A[z], %[klo]  \n\tbrhc 7f            \n\t"
#define HM_RAY_STOP_HI "cpi %A[z], %[khi]  \n\tbrsh 7f            \n\t"
#else
#define HM_RAY_STOP_LO ""
#define HM_RAY_STOP_HI ""
#endif
constexpr uint8_t kStopLo = kGridClearStop != 0 ? kCodeClearStop : 0;
constexpr uint8_t kStopHi = static_cast<uint8_t>(kStopLo << 4);
// The stop exit: with dec_stop the stop cell is decremented and counted as walked (ZH still holds
// its phase, X its byte), else left alone; minor_left = 0 and s = 1 tell the C side. Placed after
// an unconditional jump, so only the stop branches reach it.
#define HM_RAY_STOP_EXIT                                                                          \
  "7: sbrs %[e], 0     \n\trjmp 17f           \n\tlpm %[t], Z        \n\tst X, %[t]         \n\t" \
  "dec %[n]           \n\t17: clr %[ml]       \n\tinc %[s]           \n\trjmp 9f            \n\t"

inline uint16_t table_z(uint8_t odd) {
  return static_cast<uint16_t>(reinterpret_cast<uintptr_t>(&kDec) + (odd ? 256u : 0u));
}

uint8_t walk_x_fwd(Walk& w, uint8_t n) {
  uint8_t* p = w.p;
  uint16_t z = table_z(w.odd);
  uint8_t r = w.r;
  uint8_t ml = w.minor_left;
  uint8_t t, stop;
  asm volatile(
      "clr %[s]           \n\t"
      "sbrc %B[z], 0      \n\t"
      "rjmp 3f            \n\t"
      "1: ld %A[z], X     \n\t" HM_RAY_STOP_LO
      "lpm %[t], Z        \n\t"
      "st X, %[t]         \n\t"
      "inc %B[z]          \n\t"
      "sub %[r], %[dm]    \n\t"
      "brcs 5f            \n\t"
      "2: dec %[n]        \n\t"
      "breq 9f            \n\t"
      "3: ld %A[z], X     \n\t" HM_RAY_STOP_HI
      "lpm %[t], Z        \n\t"
      "st X+, %[t]        \n\t"
      "dec %B[z]          \n\t"
      "sub %[r], %[dm]    \n\t"
      "brcs 6f            \n\t"
      "4: dec %[n]        \n\t"
      "brne 1b            \n\t"
      "rjmp 9f            \n\t" HM_RAY_STOP_EXIT
      "5: add %[r], %[dM] \n\t"
      "add %A[p], %A[mb]  \n\t"
      "adc %B[p], %B[mb]  \n\t"
      "dec %[ml]          \n\t"
      "brne 2b            \n\t"
      "dec %[n]           \n\t"
      "rjmp 9f            \n\t"
      "6: add %[r], %[dM] \n\t"
      "add %A[p], %A[mb]  \n\t"
      "adc %B[p], %B[mb]  \n\t"
      "dec %[ml]          \n\t"
      "brne 4b            \n\t"
      "dec %[n]           \n\t"
      "9:                 \n\t"
      : [p] "+x"(p), [z] "+z"(z), [n] "+r"(n), [r] "+r"(r), [ml] "+r"(ml), [t] "=&r"(t),
        [s] "=&r"(stop)
      : [dm] "r"(w.d_minor), [dM] "r"(w.d_major), [mb] "r"(w.minor_bytes), [e] "r"(w.dec_stop),
        [klo] "n"(kStopLo), [khi] "n"(kStopHi)
      : "memory");
  w.p = p;
  w.odd = static_cast<uint8_t>((z >> 8) & 1u);
  w.r = r;
  w.minor_left = ml;
  return stop ? stop_walk(w, n) : n;
}

uint8_t walk_x_back(Walk& w, uint8_t n) {
  uint8_t* p = w.p;
  uint16_t z = table_z(w.odd);
  uint8_t r = w.r;
  uint8_t ml = w.minor_left;
  uint8_t t, stop;
  asm volatile(
      "clr %[s]           \n\t"
      "sbrs %B[z], 0      \n\t"
      "rjmp 1f            \n\t"
      "adiw %A[p], 1      \n\t"
      "rjmp 3f            \n\t"
      "1: ld %A[z], X     \n\t" HM_RAY_STOP_LO
      "lpm %[t], Z        \n\t"
      "st X, %[t]         \n\t"
      "inc %B[z]          \n\t"
      "sub %[r], %[dm]    \n\t"
      "brcs 5f            \n\t"
      "2: dec %[n]        \n\t"
      "breq 9f            \n\t"
      "3: ld %A[z], -X    \n\t" HM_RAY_STOP_HI
      "lpm %[t], Z        \n\t"
      "st X, %[t]         \n\t"
      "dec %B[z]          \n\t"
      "sub %[r], %[dm]    \n\t"
      "brcs 6f            \n\t"
      "4: dec %[n]        \n\t"
      "brne 1b            \n\t"
      "rjmp 9f            \n\t" HM_RAY_STOP_EXIT
      "5: add %[r], %[dM] \n\t"
      "add %A[p], %A[mb]  \n\t"
      "adc %B[p], %B[mb]  \n\t"
      "dec %[ml]          \n\t"
      "brne 2b            \n\t"
      "dec %[n]           \n\t"
      "rjmp 9f            \n\t"
      "6: add %[r], %[dM] \n\t"
      "add %A[p], %A[mb]  \n\t"
      "adc %B[p], %B[mb]  \n\t"
      "dec %[ml]          \n\t"
      "brne 4b            \n\t"
      "dec %[n]           \n\t"
      "9:                 \n\t"
      : [p] "+x"(p), [z] "+z"(z), [n] "+r"(n), [r] "+r"(r), [ml] "+r"(ml), [t] "=&r"(t),
        [s] "=&r"(stop)
      : [dm] "r"(w.d_minor), [dM] "r"(w.d_major), [mb] "r"(w.minor_bytes), [e] "r"(w.dec_stop),
        [klo] "n"(kStopLo), [khi] "n"(kStopHi)
      : "memory");
  w.odd = static_cast<uint8_t>((z >> 8) & 1u);
  w.p = w.odd ? p - 1 : p;  // the next high nibble is one byte down (loaded with -X)
  w.r = r;
  w.minor_left = ml;
  return stop ? stop_walk(w, n) : n;
}

uint8_t walk_y_fwd(Walk& w, uint8_t n) {
  uint8_t* p = w.p;
  uint16_t z = table_z(w.odd);
  uint8_t r = w.r;
  uint8_t ml = w.minor_left;
  uint8_t t, stop;
  asm volatile(
      "clr %[s]           \n\t"
      "sbrc %B[z], 0      \n\t"
      "rjmp 3f            \n\t"
      "1: ld %A[z], X     \n\t" HM_RAY_STOP_LO
      "lpm %[t], Z        \n\t"
      "st X, %[t]         \n\t"
      "add %A[p], %A[mb]  \n\t"
      "adc %B[p], %B[mb]  \n\t"
      "sub %[r], %[dm]    \n\t"
      "brcs 2f            \n\t"
      "dec %[n]           \n\t"
      "brne 1b            \n\t"
      "rjmp 9f            \n\t"
      "2: add %[r], %[dM] \n\t"
      "inc %B[z]          \n\t"
      "dec %[ml]          \n\t"
      "breq 8f            \n\t"
      "dec %[n]           \n\t"
      "brne 3f            \n\t"
      "rjmp 9f            \n\t"
      "3: ld %A[z], X     \n\t" HM_RAY_STOP_HI
      "lpm %[t], Z        \n\t"
      "st X, %[t]         \n\t"
      "add %A[p], %A[mb]  \n\t"
      "adc %B[p], %B[mb]  \n\t"
      "sub %[r], %[dm]    \n\t"
      "brcs 4f            \n\t"
      "dec %[n]           \n\t"
      "brne 3b            \n\t"
      "rjmp 9f            \n\t" HM_RAY_STOP_EXIT
      "4: add %[r], %[dM] \n\t"
      "dec %B[z]          \n\t"
      "adiw %A[p], 1      \n\t"
      "dec %[ml]          \n\t"
      "breq 8f            \n\t"
      "dec %[n]           \n\t"
      "brne 1b            \n\t"
      "rjmp 9f            \n\t"
      "8: dec %[n]        \n\t"
      "9:                 \n\t"
      : [p] "+x"(p), [z] "+z"(z), [n] "+r"(n), [r] "+r"(r), [ml] "+r"(ml), [t] "=&r"(t),
        [s] "=&r"(stop)
      : [dm] "r"(w.d_minor), [dM] "r"(w.d_major), [mb] "r"(w.major_bytes), [e] "r"(w.dec_stop),
        [klo] "n"(kStopLo), [khi] "n"(kStopHi)
      : "memory");
  w.p = p;
  w.odd = static_cast<uint8_t>((z >> 8) & 1u);
  w.r = r;
  w.minor_left = ml;
  return stop ? stop_walk(w, n) : n;
}

uint8_t walk_y_back(Walk& w, uint8_t n) {
  uint8_t* p = w.p;
  uint16_t z = table_z(w.odd);
  uint8_t r = w.r;
  uint8_t ml = w.minor_left;
  uint8_t t, stop;
  asm volatile(
      "clr %[s]           \n\t"
      "sbrc %B[z], 0      \n\t"
      "rjmp 3f            \n\t"
      "1: ld %A[z], X     \n\t" HM_RAY_STOP_LO
      "lpm %[t], Z        \n\t"
      "st X, %[t]         \n\t"
      "add %A[p], %A[mb]  \n\t"
      "adc %B[p], %B[mb]  \n\t"
      "sub %[r], %[dm]    \n\t"
      "brcs 2f            \n\t"
      "dec %[n]           \n\t"
      "brne 1b            \n\t"
      "rjmp 9f            \n\t"
      "2: add %[r], %[dM] \n\t"
      "inc %B[z]          \n\t"
      "sbiw %A[p], 1      \n\t"
      "dec %[ml]          \n\t"
      "breq 8f            \n\t"
      "dec %[n]           \n\t"
      "brne 3f            \n\t"
      "rjmp 9f            \n\t"
      "3: ld %A[z], X     \n\t" HM_RAY_STOP_HI
      "lpm %[t], Z        \n\t"
      "st X, %[t]         \n\t"
      "add %A[p], %A[mb]  \n\t"
      "adc %B[p], %B[mb]  \n\t"
      "sub %[r], %[dm]    \n\t"
      "brcs 4f            \n\t"
      "dec %[n]           \n\t"
      "brne 3b            \n\t"
      "rjmp 9f            \n\t" HM_RAY_STOP_EXIT
      "4: add %[r], %[dM] \n\t"
      "dec %B[z]          \n\t"
      "dec %[ml]          \n\t"
      "breq 8f            \n\t"
      "dec %[n]           \n\t"
      "brne 1b            \n\t"
      "rjmp 9f            \n\t"
      "8: dec %[n]        \n\t"
      "9:                 \n\t"
      : [p] "+x"(p), [z] "+z"(z), [n] "+r"(n), [r] "+r"(r), [ml] "+r"(ml), [t] "=&r"(t),
        [s] "=&r"(stop)
      : [dm] "r"(w.d_minor), [dM] "r"(w.d_major), [mb] "r"(w.major_bytes), [e] "r"(w.dec_stop),
        [klo] "n"(kStopLo), [khi] "n"(kStopHi)
      : "memory");
  w.p = p;
  w.odd = static_cast<uint8_t>((z >> 8) & 1u);
  w.r = r;
  w.minor_left = ml;
  return stop ? stop_walk(w, n) : n;
}

#else  // portable C with the same contract

inline void dec_cell(uint8_t* p, uint8_t odd) {
  *p = odd ? kDec.hi.v[*p] : kDec.lo.v[*p];
}

// True when the cell is at or above the clearing stop.
inline bool stops_clear(const uint8_t* p, uint8_t odd) {
  return himm_stops_clear(static_cast<uint8_t>(odd ? *p >> 4 : *p & 0x0Fu));
}

// Bresenham minor test: true (and the remainder updated) when this step also moves the minor axis.
inline bool minor_step(Walk& w) {
  const bool step = w.r < w.d_minor;
  w.r = static_cast<uint8_t>(w.r - w.d_minor + (step ? w.d_major : 0));
  return step;
}

template <bool kForward>
uint8_t walk_x(Walk& w, uint8_t n) {
  while (n != 0) {
    if (stops_clear(w.p, w.odd)) {
      if (w.dec_stop) {
        dec_cell(w.p, w.odd);
        --n;
      }
      return stop_walk(w, n);
    }
    dec_cell(w.p, w.odd);
    --n;
    if (kForward) {
      if (w.odd) ++w.p;
    } else {
      if (!w.odd) --w.p;
    }
    w.odd ^= 1u;
    if (minor_step(w)) {
      w.p += w.minor_bytes;
      if (--w.minor_left == 0) break;
    }
  }
  return n;
}

template <bool kForward>
uint8_t walk_y(Walk& w, uint8_t n) {
  while (n != 0) {
    if (stops_clear(w.p, w.odd)) {
      if (w.dec_stop) {
        dec_cell(w.p, w.odd);
        --n;
      }
      return stop_walk(w, n);
    }
    dec_cell(w.p, w.odd);
    --n;
    w.p += w.major_bytes;
    if (minor_step(w)) {
      if (kForward) {
        if (w.odd) ++w.p;
      } else {
        if (!w.odd) --w.p;
      }
      w.odd ^= 1u;
      if (--w.minor_left == 0) break;
    }
  }
  return n;
}

uint8_t walk_x_fwd(Walk& w, uint8_t n) {
  return walk_x<true>(w, n);
}
uint8_t walk_x_back(Walk& w, uint8_t n) {
  return walk_x<false>(w, n);
}
uint8_t walk_y_fwd(Walk& w, uint8_t n) {
  return walk_y<true>(w, n);
}
uint8_t walk_y_back(Walk& w, uint8_t n) {
  return walk_y<false>(w, n);
}

#endif

// Sets up the minor-axis events: the step that wraps the torus and the step that leaves.
void set_minor_events(Walk& w, uint8_t steps_to_wrap, uint8_t steps_to_exit) {
  if (steps_to_wrap < steps_to_exit) {
    w.minor_left = steps_to_wrap;
    w.minor_after = static_cast<uint8_t>(steps_to_exit - steps_to_wrap);
    w.minor_exit = false;
  } else {
    w.minor_left = steps_to_exit;
    w.minor_after = 0;
    w.minor_exit = true;
  }
}

}  // namespace

uint16_t cell_of_rel_mm(uint16_t u_mm) {
  return cell_div(u_mm);
}

int16_t cell_of_mm(int32_t v_mm) {
  const int32_t q = v_mm / static_cast<int32_t>(kGridCellMm);
  return static_cast<int16_t>((q * static_cast<int32_t>(kGridCellMm) > v_mm) ? q - 1 : q);
}

namespace {

// The walk behind ray_update, inlined into sonar_update too (saves a call per reading).
__attribute__((always_inline)) inline Status ray_walk(GridView& g, int16_t x0, int16_t y0,
                                                      int16_t x1, int16_t y1, RayEnd end,
                                                      uint16_t* cells_out) {
  // |x1 - x0| and |y1 - y0| exactly, in 16-bit unsigned arithmetic (no overflow, no 32-bit math).
  const bool x_fwd = x1 >= x0;
  const bool y_fwd = y1 >= y0;
  const uint16_t adx16 =
      static_cast<uint16_t>(x_fwd ? static_cast<uint16_t>(x1) - static_cast<uint16_t>(x0)
                                  : static_cast<uint16_t>(x0) - static_cast<uint16_t>(x1));
  const uint16_t ady16 =
      static_cast<uint16_t>(y_fwd ? static_cast<uint16_t>(y1) - static_cast<uint16_t>(y0)
                                  : static_cast<uint16_t>(y0) - static_cast<uint16_t>(y1));
  const bool too_long = adx16 > 255 || ady16 > 255;
  if (too_long || !g.contains(x0, y0)) {
    if (cells_out != nullptr) *cells_out = 0;
    return too_long ? Status::Invalid : Status::OutOfWindow;
  }
  const uint8_t adx = static_cast<uint8_t>(adx16);
  const uint8_t ady = static_cast<uint8_t>(ady16);
  const bool x_major = adx >= ady;
  const uint8_t w_cells = g.width();
  const uint8_t h_cells = g.height();
  // Window-relative and physical start cell (8-bit from here on: the window is < 255 cells).
  const uint8_t rx = static_cast<uint8_t>(x0 - g.origin_x());
  const uint8_t ry = static_cast<uint8_t>(y0 - g.origin_y());
  const uint8_t px = g.phys_x(x0);
  const uint8_t py = g.phys_y(y0);
  // Cells left in the window along each axis, counting the start cell.
  const uint8_t x_room = static_cast<uint8_t>(x_fwd ? w_cells - rx : rx + 1);
  const uint8_t y_room = static_cast<uint8_t>(y_fwd ? h_cells - ry : ry + 1);
  // Cells until the physical storage wraps, counting the start cell.
  const uint8_t x_phys = static_cast<uint8_t>(x_fwd ? w_cells - px : px + 1);
  const uint8_t y_phys = static_cast<uint8_t>(y_fwd ? h_cells - py : py + 1);
  const int16_t stride = g.stride();
  const int16_t plane = static_cast<int16_t>(stride * h_cells);

  Walk w;
  // A no-echo reading says nothing against the obstacle it stops at (the issue-14 rule, as in the
  // bridge's log-odds layer); an echo from farther away takes one count from it.
  w.dec_stop = static_cast<uint8_t>(end == RayEnd::Hit);
  w.p = g.row(py) + (px >> 1);
  w.odd = static_cast<uint8_t>(px & 1u);
  w.d_major = x_major ? adx : ady;
  w.d_minor = x_major ? ady : adx;
  w.r = static_cast<uint8_t>(w.d_major - 1 - (w.d_major >> 1));
  // The line has d_major + 1 cells; it reaches its end cell when they fit the room (<= 254).
  const uint8_t major_room = x_major ? x_room : y_room;
  const bool reaches_end = w.d_major < major_room;
  uint8_t todo = reaches_end
                     ? (end == RayEnd::Hit ? w.d_major : static_cast<uint8_t>(w.d_major + 1u))
                     : major_room;
  uint8_t seg_left = x_major ? x_phys : y_phys;
  int16_t major_wrap;
  w.major_bytes = 0;
  if (x_major) {
    set_minor_events(w, y_phys, y_room);
    w.minor_bytes = y_fwd ? stride : static_cast<int16_t>(-stride);
    w.minor_wrap = y_fwd ? static_cast<int16_t>(-plane) : plane;
    major_wrap = x_fwd ? static_cast<int16_t>(-stride) : stride;
  } else {
    set_minor_events(w, x_phys, x_room);
    w.minor_bytes = 0;
    w.minor_wrap = x_fwd ? static_cast<int16_t>(-stride) : stride;
    w.major_bytes = y_fwd ? stride : static_cast<int16_t>(-stride);
    major_wrap = y_fwd ? static_cast<int16_t>(-plane) : plane;
  }
  uint8_t (*const walk)(Walk&, uint8_t) =
      x_major ? (x_fwd ? walk_x_fwd : walk_x_back) : (x_fwd ? walk_y_fwd : walk_y_back);
  uint8_t done = 0;
  bool inside = true;
  while (todo != 0 && inside) {
    const uint8_t seg = todo < seg_left ? todo : seg_left;
    const uint8_t walked = static_cast<uint8_t>(seg - walk(w, seg));
    todo = static_cast<uint8_t>(todo - walked);
    done = static_cast<uint8_t>(done + walked);
    seg_left = static_cast<uint8_t>(seg_left - walked);
    if (seg_left == 0) {
      w.p += major_wrap;
      seg_left = 255;
    }
    if (w.minor_left == 0) {
      if (w.minor_exit) {
        inside = false;
      } else {
        w.p += w.minor_wrap;
        w.minor_left = w.minor_after;
        w.minor_exit = true;
      }
    }
  }
  if (inside && end == RayEnd::Hit && reaches_end) {
    // The hit cell's nibble brought to the low half (a SWAP on the AVR), incremented, put back.
    uint8_t b = *w.p;
    if (w.odd) b = static_cast<uint8_t>((b << 4) | (b >> 4));
    b = static_cast<uint8_t>((b & 0xF0u) | himm_inc(static_cast<uint8_t>(b & 0x0Fu)));
    if (w.odd) b = static_cast<uint8_t>((b << 4) | (b >> 4));
    *w.p = b;
    ++done;
#if HM_CFG_GRID_GRO
    g.grow(x1, y1);
#endif
  }
  if (cells_out != nullptr) *cells_out = done;
  return Status::Ok;
}

}  // namespace

Status ray_update(GridView& g, int16_t x0, int16_t y0, int16_t x1, int16_t y1, RayEnd end,
                  uint16_t* cells_out) {
  return ray_walk(g, x0, y0, x1, y1, end, cells_out);
}

SonarMount make_sonar_mount(int16_t x_mm, int16_t y_mm, bam16_t angle_bam) {
  return SonarMount{x_mm, y_mm, angle_bam, cos_q15(angle_bam), sin_q15(angle_bam)};
}

PoseFrame make_pose_frame(const PoseMm& pose) {
  return PoseFrame{pose, cos_q15(pose.heading_bam), sin_q15(pose.heading_bam)};
}

Status sonar_update(GridView& g, const PoseFrame& frame, const SonarMount& mount,
                    const RangeSample& reading, const SonarModel& model, SonarStats& stats) {
  if (model.max_range_mm > kHimmMaxRangeMm || model.free_range_mm > model.max_range_mm ||
      model.cone_rays == 0 || model.cone_rays > 9) {
    ++stats.invalid;
    return Status::Invalid;
  }
  RayEnd end = RayEnd::Hit;
  uint16_t range_mm = reading.range_mm;
  if (reading.status == Status::NoEcho) {
    end = RayEnd::Free;
    range_mm = model.free_range_mm;
  } else if (reading.status != Status::Ok) {
    ++stats.invalid;
    return Status::Invalid;
  } else if (range_mm < model.min_range_mm) {
    ++stats.below_min;
    return Status::BelowMinRange;
  } else if (range_mm > model.max_range_mm) {
    ++stats.above_max;
    return Status::AboveMaxRange;
  }
  // Robot position window-relative (16-bit: [0, kRelMaxMm] while the robot is near the window),
  // then the sensor position in 16-bit arithmetic.
  const int32_t rx_mm = frame.pose.x_mm - g.base_x_mm();
  const int32_t ry_mm = frame.pose.y_mm - g.base_y_mm();
  if (rx_mm < 0 || ry_mm < 0 || rx_mm > static_cast<int32_t>(kRelMaxMm) ||
      ry_mm > static_cast<int32_t>(kRelMaxMm)) {
    ++stats.out_of_window;
    return Status::OutOfWindow;
  }
  const int16_t ch = frame.cos_q15;
  const int16_t sh = frame.sin_q15;
  const uint16_t ux = static_cast<uint16_t>(
      static_cast<uint16_t>(rx_mm) +
      static_cast<uint16_t>(q15_mul(mount.x_mm, ch) - q15_mul(mount.y_mm, sh)));
  const uint16_t uy = static_cast<uint16_t>(
      static_cast<uint16_t>(ry_mm) +
      static_cast<uint16_t>(q15_mul(mount.x_mm, sh) + q15_mul(mount.y_mm, ch)));
  constexpr uint16_t kLo = static_cast<uint16_t>(kRayMarginCells * kGridCellMm);
  if (static_cast<uint16_t>(ux - kLo) >= g.width_mm() ||
      static_cast<uint16_t>(uy - kLo) >= g.height_mm()) {
    ++stats.out_of_window;
    return Status::OutOfWindow;
  }
  const int16_t bx = static_cast<int16_t>(g.origin_x() - static_cast<int16_t>(kRayMarginCells));
  const int16_t by = static_cast<int16_t>(g.origin_y() - static_cast<int16_t>(kRayMarginCells));
  const int16_t x0 = static_cast<int16_t>(bx + static_cast<int16_t>(cell_div(ux)));
  const int16_t y0 = static_cast<int16_t>(by + static_cast<int16_t>(cell_div(uy)));
  const int16_t range = static_cast<int16_t>(range_mm);
  // Axis direction = heading rotation of the mount's unit vector; the two rounded products can
  // sum to +-32768, so clamp to the Q15 range.
  int16_t c =
      clamp_q15(q15_mul(ch, mount.cos_q15), static_cast<int16_t>(-q15_mul(sh, mount.sin_q15)));
  int16_t s = clamp_q15(q15_mul(sh, mount.cos_q15), q15_mul(ch, mount.sin_q15));
  bam16_t a = static_cast<bam16_t>(
      frame.pose.heading_bam + mount.angle_bam -
      ((static_cast<uint16_t>(model.cone_step_bam) * (model.cone_rays - 1u)) >> 1));
  for (uint8_t i = 0; i < model.cone_rays; ++i) {
    if (model.cone_rays > 1) {
      c = cos_q15(a);
      s = sin_q15(a);
      a = static_cast<bam16_t>(a + model.cone_step_bam);
    }
    const uint16_t ex = static_cast<uint16_t>(ux + static_cast<uint16_t>(q15_mul(range, c)));
    const uint16_t ey = static_cast<uint16_t>(uy + static_cast<uint16_t>(q15_mul(range, s)));
    uint16_t n = 0;
    ray_walk(g, x0, y0, static_cast<int16_t>(bx + static_cast<int16_t>(cell_div(ex))),
             static_cast<int16_t>(by + static_cast<int16_t>(cell_div(ey))), end, &n);
    stats.cells += n;
  }
  if (end == RayEnd::Hit) {
    ++stats.hits;
  } else {
    ++stats.no_echo;
  }
  return Status::Ok;
}

}  // namespace hm

// Design and cycle budget (ATmega2560, figures from mcu/bench in simavr, see
// mcu/core/docs/grid.md).
// - Bresenham remainder: r = dM - 1 - ((k dm + floor(dM/2)) mod dM) after cell k, so "minor step
//   on the next major step" is the unsigned borrow of r - dm, and then r += dM. One SUB and one
//   BRCS per cell, 8-bit because rays are < 256 cells.
// - Nibble pointer stepping: the cell is (byte pointer X, nibble phase). The phase lives in bit 0
//   of ZH: the two 256-byte pass-through tables are 512-aligned, so the table lookup is
//   "ZL = byte; LPM" and a phase change is INC/DEC ZH. x-major loops are unrolled by phase;
//   y-major loops switch between a low-phase and a high-phase loop on minor steps.
// - No per-cell wrap or bounds test: the physical torus wrap (at most once per axis inside the
//   window) and the window exit are events counted down per major segment / per minor step;
//   the loops return on a minor event and the C driver applies the pointer correction.
// - Clearing stop: two cycles per cell, CPI on the loaded byte and a branch that is not taken:
//   the low nibble's test reads CPI's half-carry (borrow out of bit 3), the high nibble's the
//   carry, so any stop count needs one compare and no extra table or register. The stop branch
//   leaves through a shared exit that flags the C driver, which ends the ray like a window exit.
// - Setup in 8/16-bit arithmetic (the |dx|, |dy| <= 255 check without 32-bit math, 8-bit cell
//   counts, the hit cell's nibble through SWAP): ~90 cycles less per ray than before (a 2-cell ray
//   589 against 677), which pays for the stop test on rays of up to ~45 cells.
// - Per cell 14-16 cycles plus 5-7 per minor step; an 80-cell ray averages 24.8 cycles per cell
//   over 360 directions, setup included (target 25; 24.1 before the clearing stop). The stop exit
//   (decrement the stop cell or not, Walk::dec_stop) runs at most once per ray.
// - Per reading: heading cos/sin come once per pose (PoseFrame), the mount's once at start-up
//   (SonarMount), so a reading costs 10 Q15 multiplies (FMUL-based on the AVR) and 4 exact
//   reciprocal-multiply cell conversions; no division, no trig call, no 32-bit shift loop.
