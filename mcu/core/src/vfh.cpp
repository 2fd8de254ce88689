/// @file
/// VFH: region table (built at compile time), histogram, smoothing, VFH+ valley choice
/// (contracts in hm/core/vfh.hpp; cost figures at the end of this file).
#include "hm/core/vfh.hpp"

#include <string.h>

#include "grid_tables.hpp"

#if defined(__AVR__)
#pragma GCC optimize("O2")
#endif

namespace hm {
namespace {

using grid_detail::flash_u8;

// ---- compile-time geometry (integer CORDIC and square root; no float anywhere) ----
// atan(2^-i) in units of 2^-24 turn.
constexpr int32_t kAtanTurn24[20] = {2097152, 1238021, 654136, 332050, 166669, 83416, 41718,
                                     20860,   10430,   5215,   2608,   1304,   652,   326,
                                     163,     81,      41,     20,     10,     5};

/// atan2(dy, dx) in bam (rounded) for small integers, CORDIC vectoring, 20 iterations.
constexpr uint16_t ce_atan2_bam(int32_t dy, int32_t dx) {
  int32_t x = dx * 65536;
  int32_t y = dy * 65536;
  int32_t z = 0;  // 2^-24 turn
  if (x < 0) {
    x = -x;
    y = -y;
    z = int32_t{1} << 23;
  }
  for (int i = 0; i < 20; ++i) {
    const int32_t xs = x / (int32_t{1} << i);
    const int32_t ys = y / (int32_t{1} << i);
    if (y > 0) {
      x += ys;
      y -= xs;
      z += kAtanTurn24[i];
    } else {
      x -= ys;
      y += xs;
      z -= kAtanTurn24[i];
    }
  }
  return static_cast<uint16_t>(static_cast<uint32_t>(z + 128) >> 8);
}

constexpr uint32_t ce_isqrt(uint32_t v) {
  uint32_t r = 0;
  while ((r + 1) * (r + 1) <= v) ++r;
  return r;
}

struct CellEntry {
  uint8_t sector;
  uint8_t weight;
};
struct RegionTable {
  CellEntry e[kVfhTableH][kVfhTableW];
};

constexpr RegionTable make_region_table() {
  RegionTable t{};
  constexpr int r = kVfhRadiusCells;
  for (int j = 0; j < kVfhTableH; ++j) {
    for (int i = 0; i < kVfhTableW; ++i) {
      const int dx = i - (r + 1);
      const int dy = j - r;
      CellEntry c{0, 0};
      if ((dx != 0 || dy != 0) && dx * dx + dy * dy <= r * r) {
        const uint16_t a = ce_atan2_bam(dy, dx);
        c.sector = static_cast<uint8_t>((static_cast<uint32_t>(a) * kVfhSectors) >> 16);
        const uint32_t d_q4 = ce_isqrt(static_cast<uint32_t>(dx * dx + dy * dy) * 256u);
        const int32_t w =
            static_cast<int32_t>(kVfhA) - static_cast<int32_t>((kVfhB * d_q4 + 8u) >> 4);
        c.weight = static_cast<uint8_t>(w > 0 ? w : 0);
      }
      t.e[j][i] = c;
    }
  }
  return t;
}

const RegionTable kRegion HM_GRID_FLASH = make_region_table();

/// Half-width in cells of region row j (dy = j - R): the circle dx^2 + dy^2 <= R^2.
struct RowHalf {
  uint8_t v[kVfhTableH];
};
constexpr RowHalf make_row_half() {
  RowHalf t{};
  for (int j = 0; j < kVfhTableH; ++j) {
    const int dy = j - kVfhRadiusCells;
    t.v[j] = static_cast<uint8_t>(
        ce_isqrt(static_cast<uint32_t>(kVfhRadiusCells * kVfhRadiusCells - dy * dy)));
  }
  return t;
}
const RowHalf kRowHalf HM_GRID_FLASH = make_row_half();

/// Squared counts by code (code c + 1 holds count c), scaled so that m fits 16 bits.
constexpr uint8_t kCountSq[16] = {0, 0, 1, 4, 9, 16, 25, 36, 49, 64, 81, 100, 121, 144, 169, 196};

/// Primary histogram entries saturate here so that the smoothed sums fit 16 bits exactly.
constexpr uint16_t kHistCap =
    static_cast<uint16_t>(65535u / ((kVfhSmoothL + 1u) * (kVfhSmoothL + 1u)));

inline void add_capped(uint16_t& h, uint16_t m) {
  const uint16_t room = static_cast<uint16_t>(kHistCap - h);
  h = m >= room ? kHistCap : static_cast<uint16_t>(h + m);
}

/// Circular distance between sectors, 0..n/2.
inline uint8_t sector_dist(uint8_t a, uint8_t b) {
  const uint8_t d = static_cast<uint8_t>(a > b ? a - b : b - a);
  return static_cast<uint8_t>(d > kVfhSectors / 2 ? kVfhSectors - d : d);
}
/// k + d modulo the sector count, for |d| < kVfhSectors.
inline uint8_t sector_add(uint8_t k, int16_t d) {
  int16_t v = static_cast<int16_t>(k + d);
  if (v < 0) v = static_cast<int16_t>(v + kVfhSectors);
  if (v >= kVfhSectors) v = static_cast<int16_t>(v - kVfhSectors);
  return static_cast<uint8_t>(v);
}

}  // namespace

void vfh_cell_entry(int8_t dx, int8_t dy, uint8_t& sector, uint8_t& weight) {
  constexpr int8_t r = static_cast<int8_t>(kVfhRadiusCells);
  if (dx < -r - 1 || dx > r + 1 || dy < -r || dy > r) {
    sector = 0;
    weight = 0;
    return;
  }
  const CellEntry* e = &kRegion.e[dy + r][dx + r + 1];
  sector = flash_u8(&e->sector);
  weight = flash_u8(&e->weight);
}

namespace {

/// Walks the sectors of a bit-per-sector histogram in order (no variable shifts: the AVR has no
/// barrel shifter, and evaluate() visits every sector twice).
struct BitCursor {
  explicit BitCursor(uint8_t* bits) : byte(bits), bit(1), k(0) {}
  bool set() const { return (*byte & bit) != 0; }
  void next() {
    ++k;
    bit = static_cast<uint8_t>(bit << 1);
    if (bit == 0) {
      bit = 1;
      ++byte;
    }
  }
  uint8_t* byte;  ///< byte holding sector k
  uint8_t bit;    ///< sector k's mask in it
  uint8_t k;      ///< sector
};

}  // namespace

Vfh::Vfh() : hist_(), smooth_(), blocked_(), prev_sector_(0), has_prev_(false) {}

void Vfh::reset() {
  memset(blocked_, 0, sizeof blocked_);
  has_prev_ = false;
  prev_sector_ = 0;
}

// Adds the cells of one byte (code pair @p b) with table entries te[0] (low nibble) and te[1].
inline void add_pair(uint16_t* hist, uint8_t b, const CellEntry* te) {
  const uint8_t lo = static_cast<uint8_t>(b & 0x0Fu);
  const uint8_t hi = static_cast<uint8_t>(b >> 4);
  if (lo >= 2u) {
    const uint16_t m = static_cast<uint16_t>(
        static_cast<uint16_t>(kCountSq[lo] * static_cast<uint16_t>(flash_u8(&te[0].weight))) >>
        kVfhMagShift);
    add_capped(hist[flash_u8(&te[0].sector)], m);
  }
  if (hi >= 2u) {
    const uint16_t m = static_cast<uint16_t>(
        static_cast<uint16_t>(kCountSq[hi] * static_cast<uint16_t>(flash_u8(&te[1].weight))) >>
        kVfhMagShift);
    add_capped(hist[flash_u8(&te[1].sector)], m);
  }
}

// Skips the unknown/free byte pairs at the start of the @p n bytes from @p q. Returns where
// processing must resume (n updated to the bytes left from there, 0 = nothing left): on the
// AVR the first byte *pair* holding a positive count (11 cycles per empty pair), elsewhere the
// first such byte. Either is correct: add_pair() ignores empty cells.
inline const uint8_t* skip_empty(const uint8_t* q, uint8_t& n) {
#if defined(__AVR__)
  uint8_t t, u;
  asm volatile(
      "cpi %[n], 2        \n\t"
      "brlo 3f            \n\t"
      "1: ld %[t], X+     \n\t"
      "ld %[u], X+        \n\t"
      "or %[t], %[u]      \n\t"
      "andi %[t], 0xEE    \n\t"
      "brne 2f            \n\t"
      "subi %[n], 2       \n\t"
      "cpi %[n], 2        \n\t"
      "brsh 1b            \n\t"
      "3: tst %[n]        \n\t"
      "breq 9f            \n\t"
      "ld %[t], X         \n\t"
      "andi %[t], 0xEE    \n\t"
      "brne 9f            \n\t"
      "clr %[n]           \n\t"
      "rjmp 9f            \n\t"
      "2: sbiw %A[q], 2   \n\t"
      "9:                 \n\t"
      : [q] "+x"(q), [n] "+d"(n), [t] "=&d"(t), [u] "=&r"(u)
      :
      : "memory");
  return q;
#else
  while (n != 0 && (*q & 0xEEu) == 0) {
    ++q;
    --n;
  }
  return q;
#endif
}

// Adds the @p n bytes from @p q (table entries te, two per byte) to the histogram.
inline void scan_bytes(uint16_t* hist, const uint8_t* q, uint8_t n, const CellEntry* te) {
  const uint8_t* const q0 = q;
  while (n != 0) {
    q = skip_empty(q, n);
    if (n == 0) break;
    const CellEntry* e = te + 2 * (q - q0);
    add_pair(hist, q[0], e);
    if (n == 1) break;
    add_pair(hist, q[1], e + 2);
    q += 2;
    n = static_cast<uint8_t>(n - 2u);
  }
}

void Vfh::build_histogram(const GridView& g, int16_t rx, int16_t ry) {
  uint16_t* const hist = hist_ + kVfhSmoothL;
  for (uint16_t* h = hist; h != hist + kVfhSectors; ++h) *h = 0;  // smooth() fills the wrap copies
  constexpr uint8_t r = kVfhRadiusCells;
  const uint8_t w = g.width();
  const uint8_t h = g.height();
  const uint8_t stride = g.stride();
  const uint8_t pxc = g.phys_x(rx);
  uint8_t py = g.phys_y(static_cast<int16_t>(ry - r));
  const uint8_t* const base = g.row(0);
  const uint8_t* row = g.row(py);
  const CellEntry* trow = &kRegion.e[0][0];
  for (uint8_t j = 0; j < kVfhTableH; ++j, trow += kVfhTableW) {
    const uint8_t half = flash_u8(&kRowHalf.v[j]);
    const uint8_t px = static_cast<uint8_t>(pxc >= half ? pxc - half : pxc + w - half);
    // Byte-aligned: half + 1 bytes cover the row's 2 half + 1 cells, starting one column early
    // when the first one is a high nibble (the extra cell has weight 0 in the table).
    const uint8_t odd = static_cast<uint8_t>(px & 1u);
    const uint8_t bytes = static_cast<uint8_t>(half + 1u);
    const uint8_t byte0 = static_cast<uint8_t>(px >> 1);
    const CellEntry* te = trow + (r + 1 - half - odd);
    // The row may wrap around the torus once: n1 bytes from byte0, then the rest from its start.
    const uint8_t room = static_cast<uint8_t>(stride - byte0);
    if (room >= bytes) {
      scan_bytes(hist, row + byte0, bytes, te);
    } else {
      scan_bytes(hist, row + byte0, room, te);
      scan_bytes(hist, row, static_cast<uint8_t>(bytes - room), te + 2 * room);
    }
    row += stride;
    if (++py == h) {
      py = 0;
      row = base;
    }
  }
}

void Vfh::smooth() {
  // Triangle weights (1..l+1..1) = box(l+1) applied twice, as running sums over hist_, which
  // holds h[k] at hist_[l + k] with l wrapped copies on each side (ext[i] = h[(i - l) mod n]).
  // Entries are capped at kHistCap, so every sum fits 16 bits exactly (unsigned wrap in the
  // running differences cancels). box[i] = ext[i] + .. + ext[i+l] for i in [0, n + l);
  // t_k = box[k] + .. + box[k+l] = sum over |j| <= l of (l + 1 - |j|) h[k + j].
  constexpr uint8_t n = kVfhSectors;
  constexpr uint8_t l = kVfhSmoothL;
  static_assert(2u * l + 1u <= n, "smoothing window wider than the circle");
  memcpy(hist_, hist_ + n, l * sizeof(uint16_t));
  memcpy(hist_ + n + l, hist_ + l, l * sizeof(uint16_t));
  uint16_t box[n + l];
  uint16_t s = 0;
  for (uint8_t i = 0; i <= l; ++i) s = static_cast<uint16_t>(s + hist_[i]);
  const uint16_t* add = hist_ + l + 1;
  const uint16_t* sub = hist_;
  uint16_t* o = box;
  for (uint8_t i = n + l - 1; i != 0; --i) {
    *o++ = s;
    s = static_cast<uint16_t>(s + *add++ - *sub++);
  }
  *o = s;
  uint16_t t = 0;
  for (uint8_t i = 0; i <= l; ++i) t = static_cast<uint16_t>(t + box[i]);
  const uint16_t* badd = box + l + 1;
  const uint16_t* bsub = box;
  uint16_t* out = smooth_;
  for (uint8_t k = n - 1; k != 0; --k) {
    *out++ = t;
    t = static_cast<uint16_t>(t + *badd++ - *bsub++);
  }
  *out = t;
}

Status Vfh::evaluate(const GridView& g, int16_t rx, int16_t ry, bam16_t target_bam,
                     bam16_t heading_bam, const VfhParams& p, VfhResult& out) {
  constexpr int16_t r = kVfhRadiusCells;
  if (!g.contains(static_cast<int16_t>(rx - r - 1), static_cast<int16_t>(ry - r)) ||
      !g.contains(static_cast<int16_t>(rx + r + 1), static_cast<int16_t>(ry + r))) {
    return Status::OutOfWindow;
  }
  build_histogram(g, rx, ry);
  smooth();
  uint8_t n_free = 0;
  const uint16_t tau_high = p.tau_high;
  const uint16_t tau_low = p.tau_low;
  const uint16_t* sm = smooth_;
  for (BitCursor c(blocked_); c.k < kVfhSectors; c.next()) {
    const uint16_t v = *sm++;
    if (v > tau_high) {
      *c.byte = static_cast<uint8_t>(*c.byte | c.bit);
    } else if (v < tau_low) {
      *c.byte = static_cast<uint8_t>(*c.byte & static_cast<uint8_t>(~c.bit));
    }
    if (!c.set()) ++n_free;
  }
  const uint8_t heading_sector = vfh_sector_of(heading_bam);
  const uint8_t target_sector = vfh_sector_of(target_bam);
  out.density_ahead = smooth_[heading_sector];
  if (n_free == 0) {
    out.steer_bam = heading_bam;
    out.speed_mm_s = 0;
    out.sector = heading_sector;
    has_prev_ = false;
    return Status::Full;
  }
  const uint8_t prev = has_prev_ ? prev_sector_ : heading_sector;
  uint16_t best_cost = 0xFFFFu;
  uint8_t best = target_sector;
  auto consider = [&](uint8_t c) {
    const uint16_t cost = static_cast<uint16_t>(p.mu_target * sector_dist(c, target_sector) +
                                                p.mu_current * sector_dist(c, heading_sector) +
                                                p.mu_previous * sector_dist(c, prev));
    if (cost < best_cost) {
      best_cost = cost;
      best = c;
    }
  };
  if (n_free == kVfhSectors) {
    best = target_sector;
  } else {
    // Scan once around the circle starting at a blocked sector, so every valley is seen whole.
    BitCursor c(blocked_);
    while (!c.set()) c.next();
    uint8_t len = 0;
    uint8_t first = 0;
    for (uint8_t i = 0; i <= kVfhSectors; ++i) {
      const uint8_t k = c.k;
      if (i != kVfhSectors && !c.set()) {
        if (len == 0) first = k;
        ++len;
      } else if (len != 0) {
        // Valley of len free sectors from `first` counter-clockwise.
        const uint8_t last = sector_add(first, static_cast<int16_t>(len - 1));
        if (len >= p.s_max) {
          consider(sector_add(first, static_cast<int16_t>(p.s_max / 2)));
          consider(sector_add(last, static_cast<int16_t>(-(p.s_max / 2))));
          const uint8_t off = static_cast<uint8_t>(
              target_sector >= first ? target_sector - first : target_sector + kVfhSectors - first);
          if (off < len) consider(target_sector);
        } else {
          consider(sector_add(first, static_cast<int16_t>((len - 1) / 2)));
        }
        len = 0;
      }
      c.next();
      if (c.k == kVfhSectors) c = BitCursor(blocked_);
    }
  }
  out.sector = best;
  out.steer_bam = best == target_sector ? target_bam : vfh_sector_center(best);
  prev_sector_ = best;
  has_prev_ = true;
  const uint8_t shift = p.h_m_shift > 15 ? 15 : p.h_m_shift;
  const uint16_t hm = static_cast<uint16_t>(1u << shift);
  const uint16_t hc = out.density_ahead < hm ? out.density_ahead : hm;
  out.speed_mm_s = static_cast<uint16_t>(
      (static_cast<uint32_t>(p.v_max_mm_s) * static_cast<uint16_t>(hm - hc)) >> shift);
  return Status::Ok;
}

}  // namespace hm

// Cost notes (ATmega2560, mcu/bench in simavr, 72 sectors, R = 16, l = 5): ~12,500 cycles per
// evaluation: ~6,500 for the histogram (415 bytes of the circular region; two bytes of
// unknown/free cells are skipped in 11 cycles, an occupied cell costs two LPM reads, one MUL
// and a capped add),
// ~3,900 for the smoothing, ~2,100 for thresholds, valleys and speed. The circular region (cells
// with d <= R) keeps the histogram isotropic and skips the square's corners (21% fewer bytes).
// A whole-window histogram (80 x 80 cells) would cost ~6x more for obstacles VFH does not need.
