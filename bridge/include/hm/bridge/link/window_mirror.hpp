/// @file
/// WindowMirror: the firmware's HIMM window as the bridge last heard it, from GridDelta frames
/// alone (no strips, no global map): the HandyBoard lab's "dump the map to the PC and view it".
/// Cells hold the firmware's 4-bit codes (0 never observed, count + 1 otherwise; hm/core/himm.hpp).
/// The window keeps its cells when it scrolls (cells that stay keep their code, cells that enter
/// start never observed, as in the firmware's grid), and a MapSnapshotRequest after each Hello
/// makes the firmware resend all of it.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "hm/bridge/mapping/export.hpp"
#include "hm/proto/messages.hpp"

namespace hm::link {

/// Mirror of one firmware window of w x h codes. Not thread-safe.
class WindowMirror {
 public:
  /// Empties the mirror for a window of @p w_cells x @p h_cells (from Hello; 0 x 0: no window).
  void reset(uint16_t w_cells, uint16_t h_cells);
  /// Applies one GridDelta: moves the window to its origin first (see the file comment), then
  /// sets its cells. Cells with an index outside the window are ignored.
  void apply(const proto::GridDelta& d);
  /// True once a delta arrived since the last reset().
  bool valid() const { return valid_; }
  uint16_t width_cells() const { return w_; }
  uint16_t height_cells() const { return h_; }
  /// Global cell coordinates of the window's (0, 0) cell (the last delta's).
  int32_t origin_x_cells() const { return ox_; }
  int32_t origin_y_cells() const { return oy_; }
  /// Code of window cell (x, y), 0 <= x < w, 0 <= y < h.
  uint8_t code(int32_t x, int32_t y) const { return codes_[size_t(y) * w_ + size_t(x)]; }
  /// Cells observed (code above 0).
  uint32_t observed_cells() const;

 private:
  uint16_t w_ = 0;
  uint16_t h_ = 0;
  int32_t ox_ = 0;
  int32_t oy_ = 0;
  bool valid_ = false;
  std::vector<uint8_t> codes_;
  std::vector<uint8_t> scratch_;
};

/// Writes the mirror as a PGM (one pixel per cell, north up: never observed 205, observed free
/// (count 0) white, count_max black, in between in steps) to @p pgm_path and as a PNG scaled
/// up to about 256 pixels to @p png_path. Fails when the mirror holds no window.
mapping::IoResult write_window_images(const WindowMirror& m, uint8_t count_max,
                                      const std::string& pgm_path, const std::string& png_path);

}  // namespace hm::link
