/// @file
/// GridView: window bookkeeping, scrolling with strip eviction, restore, decay, GRO and hash
/// (contracts in hm/core/grid.hpp).
#include "hm/core/grid.hpp"

#include <string.h>

#include "hm/core/assert.hpp"

namespace hm {

GridView::GridView(uint8_t* cells, uint8_t w, uint8_t h, int16_t origin_x, int16_t origin_y)
    : cells_(cells),
      w_(w),
      h_(h),
      stride_(static_cast<uint8_t>(w / 2u)),
      px0_(0),
      py0_(0),
      ox_(origin_x),
      oy_(origin_y),
      decay_clock_(0),
      decay_period_(kGridDecayTicks),
      base_x_mm_(0),
      base_y_mm_(0) {
  HM_ASSERT(0x0301, cells != nullptr && w % 2u == 0 && h % 2u == 0 && w >= 4 && h >= 4 &&
                        w <= kGridStripMaxCells && h <= kGridStripMaxCells);
  clear();
  update_base();
}

void GridView::update_base() {
  base_x_mm_ = (static_cast<int32_t>(ox_) - static_cast<int32_t>(kRayMarginCells)) * kGridCellMm;
  base_y_mm_ = (static_cast<int32_t>(oy_) - static_cast<int32_t>(kRayMarginCells)) * kGridCellMm;
}

void GridView::clear() {
  memset(cells_, 0, bytes());
}

uint8_t GridView::get_phys(uint8_t px, uint8_t py) const {
  const uint8_t b = row(py)[px >> 1];
  return static_cast<uint8_t>((px & 1u) ? static_cast<uint8_t>(b >> 4)
                                        : static_cast<uint8_t>(b & 0x0Fu));
}

void GridView::set_phys(uint8_t px, uint8_t py, uint8_t code) {
  uint8_t* p = row(py) + (px >> 1);
  *p = (px & 1u) ? static_cast<uint8_t>((*p & 0x0Fu) | static_cast<uint8_t>(code << 4))
                 : static_cast<uint8_t>((*p & 0xF0u) | code);
}

uint8_t GridView::code_at(int16_t x, int16_t y) const {
  if (!contains(x, y)) return kCodeUnknown;
  return get_phys(phys_x(x), phys_y(y));
}

Status GridView::set_code(int16_t x, int16_t y, uint8_t code) {
  HM_ASSERT(0x0302, code <= 15u);
  if (!contains(x, y)) return Status::OutOfWindow;
  set_phys(phys_x(x), phys_y(y), code);
  return Status::Ok;
}

// Emits the first (left) or last column, then clears it and moves the origin one column.
bool GridView::evict_column(bool left, StripSink sink, void* ctx, Status& st) {
  const uint8_t px = left ? px0_ : static_cast<uint8_t>(px0_ == 0 ? w_ - 1 : px0_ - 1);
  EvictedStrip s;
  s.x0_cells = left ? ox_ : static_cast<int16_t>(ox_ + w_ - 1);
  s.y0_cells = oy_;
  s.axis = kStripAlongY;
  s.len = h_;
  memset(s.packed, 0, sizeof s.packed);
  bool any = false;
  uint8_t py = py0_;
  for (uint8_t i = 0; i < h_; ++i) {
    const uint8_t c = get_phys(px, py);
    any = any || c != kCodeUnknown;
    const uint8_t nib = (i & 1u) ? static_cast<uint8_t>(c << 4) : c;
    s.packed[i >> 1] = static_cast<uint8_t>(s.packed[i >> 1] | nib);
    py = static_cast<uint8_t>(py + 1u == h_ ? 0 : py + 1u);
  }
  if (any && sink != nullptr) {
    st = sink(ctx, s);
    if (st != Status::Ok) return false;
  }
  for (uint8_t y = 0; y < h_; ++y) set_phys(px, y, kCodeUnknown);
  if (left) {
    ++ox_;
    px0_ = static_cast<uint8_t>(px0_ + 1u == w_ ? 0 : px0_ + 1u);
  } else {
    --ox_;
    px0_ = px;
  }
  return true;
}

bool GridView::evict_row(bool bottom, StripSink sink, void* ctx, Status& st) {
  const uint8_t py = bottom ? py0_ : static_cast<uint8_t>(py0_ == 0 ? h_ - 1 : py0_ - 1);
  EvictedStrip s;
  s.x0_cells = ox_;
  s.y0_cells = bottom ? oy_ : static_cast<int16_t>(oy_ + h_ - 1);
  s.axis = kStripAlongX;
  s.len = w_;
  memset(s.packed, 0, sizeof s.packed);
  bool any = false;
  uint8_t px = px0_;
  for (uint8_t i = 0; i < w_; ++i) {
    const uint8_t c = get_phys(px, py);
    any = any || c != kCodeUnknown;
    const uint8_t nib = (i & 1u) ? static_cast<uint8_t>(c << 4) : c;
    s.packed[i >> 1] = static_cast<uint8_t>(s.packed[i >> 1] | nib);
    px = static_cast<uint8_t>(px + 1u == w_ ? 0 : px + 1u);
  }
  if (any && sink != nullptr) {
    st = sink(ctx, s);
    if (st != Status::Ok) return false;
  }
  memset(row(py), 0, stride_);
  if (bottom) {
    ++oy_;
    py0_ = static_cast<uint8_t>(py0_ + 1u == h_ ? 0 : py0_ + 1u);
  } else {
    --oy_;
    py0_ = py;
  }
  return true;
}

Status GridView::scroll_to(int16_t new_x, int16_t new_y, StripSink sink, void* ctx) {
  Status st = Status::Ok;
  // After a full window of steps every cell is unobserved: jump the rest (nothing to emit).
  while (ox_ != new_x) {
    const int32_t d = static_cast<int32_t>(new_x) - ox_;
    if (d >= w_ || d <= -static_cast<int32_t>(w_)) {
      bool empty = true;
      for (uint16_t i = 0; i < bytes() && empty; ++i) empty = cells_[i] == 0;
      if (empty) {
        ox_ = new_x;
        px0_ = 0;
        break;
      }
    }
    if (!evict_column(d > 0, sink, ctx, st)) {
      update_base();
      return st;
    }
  }
  while (oy_ != new_y) {
    const int32_t d = static_cast<int32_t>(new_y) - oy_;
    if (d >= h_ || d <= -static_cast<int32_t>(h_)) {
      bool empty = true;
      for (uint16_t i = 0; i < bytes() && empty; ++i) empty = cells_[i] == 0;
      if (empty) {
        oy_ = new_y;
        py0_ = 0;
        break;
      }
    }
    if (!evict_row(d > 0, sink, ctx, st)) {
      update_base();
      return st;
    }
  }
  update_base();
  return Status::Ok;
}

Status GridView::restore_strip(const EvictedStrip& strip) {
  if (strip.axis > kStripAlongY || strip.len == 0 || strip.len > kGridStripMaxCells)
    return Status::Invalid;
  bool inside = false;
  for (uint8_t i = 0; i < strip.len; ++i) {
    const int16_t x =
        static_cast<int16_t>(strip.axis == kStripAlongX ? strip.x0_cells + i : strip.x0_cells);
    const int16_t y =
        static_cast<int16_t>(strip.axis == kStripAlongY ? strip.y0_cells + i : strip.y0_cells);
    if (!contains(x, y)) continue;
    inside = true;
    const uint8_t px = phys_x(x);
    const uint8_t py = phys_y(y);
    if (get_phys(px, py) == kCodeUnknown) set_phys(px, py, strip_code(strip, i));
  }
  return inside ? Status::Ok : Status::OutOfWindow;
}

void GridView::decay() {
  const uint16_t n = bytes();
  for (uint16_t i = 0; i < n; ++i) {
    const uint8_t b = cells_[i];
    if (b == 0x00u || b == 0x11u) continue;  // unknown/free pairs: the common case
    cells_[i] = static_cast<uint8_t>(himm_decay(static_cast<uint8_t>(b & 0x0Fu)) |
                                     (himm_decay(static_cast<uint8_t>(b >> 4)) << 4));
  }
}

bool GridView::tick() {
  if (decay_period_ == 0 || ++decay_clock_ < decay_period_) return false;
  decay_clock_ = 0;
  decay();
  return true;
}

Status GridView::grow(int16_t x, int16_t y) {
  if (!contains(x, y)) return Status::OutOfWindow;
  uint16_t sum_cv = 0;
  for (int8_t dy = -1; dy <= 1; ++dy) {
    for (int8_t dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      sum_cv =
          static_cast<uint16_t>(sum_cv + count_from_code(code_at(static_cast<int16_t>(x + dx),
                                                                 static_cast<int16_t>(y + dy))));
    }
  }
  const uint8_t px = phys_x(x);
  const uint8_t py = phys_y(y);
  const uint8_t c = get_phys(px, py);
  if (c != kCodeUnknown) set_phys(px, py, himm_gro(c, sum_cv));
  return Status::Ok;
}

namespace {
inline uint32_t fnv1a(uint32_t h, uint8_t b) {
  return (h ^ b) * 16777619u;
}
}  // namespace

uint32_t GridView::hash() const {
  uint32_t h = 2166136261u;
  const uint16_t ux = static_cast<uint16_t>(ox_);
  const uint16_t uy = static_cast<uint16_t>(oy_);
  h = fnv1a(h, static_cast<uint8_t>(ux & 0xFFu));
  h = fnv1a(h, static_cast<uint8_t>(ux >> 8));
  h = fnv1a(h, static_cast<uint8_t>(uy & 0xFFu));
  h = fnv1a(h, static_cast<uint8_t>(uy >> 8));
  uint8_t py = py0_;
  for (uint8_t j = 0; j < h_; ++j) {
    uint8_t px = px0_;
    for (uint8_t i = 0; i < w_; i = static_cast<uint8_t>(i + 2u)) {
      const uint8_t lo = get_phys(px, py);
      px = static_cast<uint8_t>(px + 1u == w_ ? 0 : px + 1u);
      const uint8_t hi = get_phys(px, py);
      px = static_cast<uint8_t>(px + 1u == w_ ? 0 : px + 1u);
      h = fnv1a(h, static_cast<uint8_t>(lo | (hi << 4)));
    }
    py = static_cast<uint8_t>(py + 1u == h_ ? 0 : py + 1u);
  }
  return h;
}

}  // namespace hm
