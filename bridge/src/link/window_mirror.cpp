/// @file
/// WindowMirror (window_mirror.hpp).
#include "hm/bridge/link/window_mirror.hpp"

#include <algorithm>

namespace hm::link {

void WindowMirror::reset(uint16_t w_cells, uint16_t h_cells) {
  w_ = w_cells;
  h_ = h_cells;
  valid_ = false;
  codes_.assign(size_t(w_) * h_, 0);
}

void WindowMirror::apply(const proto::GridDelta& d) {
  if (w_ == 0 || h_ == 0) return;
  if (valid_ && (d.origin_x_cells != ox_ || d.origin_y_cells != oy_)) {
    const int32_t dx = d.origin_x_cells - ox_;
    const int32_t dy = d.origin_y_cells - oy_;
    scratch_.assign(codes_.size(), 0);
    for (int32_t y = 0; y < h_; ++y) {
      for (int32_t x = 0; x < w_; ++x) {
        const int32_t sx = x + dx;
        const int32_t sy = y + dy;
        if (sx >= 0 && sy >= 0 && sx < w_ && sy < h_) {
          scratch_[size_t(y) * w_ + size_t(x)] = codes_[size_t(sy) * w_ + size_t(sx)];
        }
      }
    }
    codes_.swap(scratch_);
  }
  ox_ = d.origin_x_cells;
  oy_ = d.origin_y_cells;
  valid_ = true;
  for (uint8_t i = 0; i < d.count && i < proto::GridDelta::kMaxCells; ++i) {
    const proto::CellValue& c = d.cells[i];
    // Observed cells only, with their count: the code is count + 1 (hm/core/himm.hpp).
    if (c.cell_index < codes_.size()) codes_[c.cell_index] = static_cast<uint8_t>(c.value + 1);
  }
}

uint32_t WindowMirror::observed_cells() const {
  return uint32_t(std::count_if(codes_.begin(), codes_.end(), [](uint8_t c) { return c > 0; }));
}

mapping::IoResult write_window_images(const WindowMirror& m, uint8_t count_max,
                                      const std::string& pgm_path, const std::string& png_path) {
  if (!m.valid() || m.width_cells() == 0 || m.height_cells() == 0) {
    return mapping::IoResult{false, "no firmware window received (no GridDelta yet)"};
  }
  const int32_t w = m.width_cells();
  const int32_t h = m.height_cells();
  const int32_t top = std::max<int32_t>(1, count_max);  // a count at the ceiling is black
  std::vector<uint8_t> gray(size_t(w) * size_t(h));
  for (int32_t row = 0; row < h; ++row) {
    const int32_t y = h - 1 - row;  // north up
    for (int32_t x = 0; x < w; ++x) {
      const int32_t code = m.code(x, y);
      const int32_t count = std::min<int32_t>(code - 1, top);
      gray[size_t(row) * size_t(w) + size_t(x)] =
          static_cast<uint8_t>(code == 0 ? 205 : 254 - (count * 254 + top / 2) / top);
    }
  }
  const int32_t scale = std::max(1, 256 / std::max(w, h));
  return mapping::write_gray_images(pgm_path, png_path, w, h, gray, scale);
}

}  // namespace hm::link
