/// @file
/// The scrolling HIMM window: 4-bit cell codes packed two per byte, toroidally indexed so that
/// following the robot never copies memory. Grid<W,H> owns the bytes; GridView is the size-free
/// handle every algorithm takes.
///
/// Coordinates: world cells (int16_t, cell i covers [i*cell_mm, (i+1)*cell_mm) mm). The window
/// covers world cells [origin_x, origin_x + W) x [origin_y, origin_y + H). Physical storage:
/// row py holds W/2 bytes; the cell at physical column px is the low nibble of byte px/2 when px
/// is even, the high nibble when odd. World column origin_x lives at physical column phys_x0.
///
/// Scrolling: when the origin moves one cell, the row or column that leaves is emitted once as
/// an EvictedStrip through the caller's sink and then cleared to "never observed"; strips whose
/// cells are all unobserved are not emitted. A re-entered area starts from "never observed" and
/// takes whatever the bridge sends back with restore_strip() (see the end of the file).
///
/// RAM: W*H/2 bytes of cells + sizeof(GridView) (23 bytes on AVR) of bookkeeping.
/// HM_ASSERT ids: 0x0301 bad dimensions, 0x0302 code > 15.
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "hm/core/grid_config.hpp"
#include "hm/core/himm.hpp"
#include "hm/core/status.hpp"

namespace hm {

/// One row or column that left the window, codes packed like the grid (cell i in the low nibble
/// of packed[i/2] when i is even). Core-side form of the wire strip message.
struct EvictedStrip {
  int16_t x0_cells;  ///< world cell of the strip's first cell
  int16_t y0_cells;
  uint8_t axis;  ///< kStripAlongX: cell i at (x0 + i, y0); kStripAlongY: at (x0, y0 + i)
  uint8_t len;   ///< number of cells, 1..kGridStripMaxCells
  uint8_t packed[(kGridStripMaxCells + 1) / 2];
};
constexpr uint8_t kStripAlongX = 0;
constexpr uint8_t kStripAlongY = 1;

/// Code of cell @p i of a strip.
inline uint8_t strip_code(const EvictedStrip& s, uint8_t i) {
  const uint8_t b = s.packed[i >> 1];
  return static_cast<uint8_t>((i & 1u) ? static_cast<uint8_t>(b >> 4)
                                       : static_cast<uint8_t>(b & 0x0Fu));
}

/// Where evicted strips go. Returns Ok when the strip was taken; any other status stops the
/// scroll before that strip's cells are cleared (nothing is lost, the caller retries later).
using StripSink = Status (*)(void* ctx, const EvictedStrip& strip);

/// Size-free handle on a window's cells and its place in the world.
class GridView {
 public:
  /// Binds @p cells (w * h / 2 bytes, w and h even, 4..254) and clears it to "never observed"
  /// with the window origin at world cell (origin_x, origin_y). Bad sizes: HM_ASSERT 0x0301.
  GridView(uint8_t* cells, uint8_t w, uint8_t h, int16_t origin_x = 0, int16_t origin_y = 0);

  uint8_t width() const { return w_; }      ///< window width, cells
  uint8_t height() const { return h_; }     ///< window height, cells
  int16_t origin_x() const { return ox_; }  ///< world cell of the window's first column
  int16_t origin_y() const { return oy_; }  ///< world cell of the window's first row
  uint16_t bytes() const { return static_cast<uint16_t>(stride_ * h_); }  ///< cell storage size

  /// True when world cell (x, y) lies in the window.
  bool contains(int16_t x, int16_t y) const {
    return static_cast<uint16_t>(x - ox_) < w_ && static_cast<uint16_t>(y - oy_) < h_;
  }
  /// Code of world cell (x, y); kCodeUnknown outside the window.
  uint8_t code_at(int16_t x, int16_t y) const;
  /// Sets world cell (x, y) to @p code (0..15, HM_ASSERT 0x0302). Returns OutOfWindow outside.
  Status set_code(int16_t x, int16_t y, uint8_t code);
  /// Clears every cell to "never observed"; the origin stays.
  void clear();

  /// Moves the window origin to world cell (new_x, new_y), one row/column at a time (x first),
  /// emitting every leaving row/column that holds an observed cell through @p sink. Returns Ok,
  /// or the sink's status when it refused a strip (the window then stops just before it).
  Status scroll_to(int16_t new_x, int16_t new_y, StripSink sink, void* ctx);
  /// scroll_to() with the window centred on world cell (cx, cy) (origin = c - size/2).
  Status center_on(int16_t cx, int16_t cy, StripSink sink, void* ctx) {
    return scroll_to(static_cast<int16_t>(cx - w_ / 2), static_cast<int16_t>(cy - h_ / 2), sink,
                     ctx);
  }
  /// Writes the observed cells of a strip the bridge sent back into window cells that are still
  /// "never observed" (newer firmware observations win). Returns OutOfWindow when no cell of
  /// the strip lies in the window, Invalid for a bad axis/len, else Ok.
  Status restore_strip(const EvictedStrip& strip);

  /// One decay step over the whole window: every positive count drops by one.
  void decay();
  /// Advances the decay clock by one tick; every decay_period() ticks runs decay() and returns
  /// true. With a period of 0 (the default, kGridDecayTicks) it does nothing and returns false.
  bool tick();
  /// Sets the decay period in ticks (0 = off); restarts the decay clock.
  void set_decay_period(uint16_t ticks) {
    decay_period_ = ticks;
    decay_clock_ = 0;
  }
  uint16_t decay_period() const { return decay_period_; }  ///< ticks per decay step, 0 = off

  /// Growth-rate operator on world cell (x, y): adds the 8 neighbours' counts >> kGridGroShift.
  /// Returns OutOfWindow outside the window.
  Status grow(int16_t x, int16_t y);

  /// FNV-1a 32-bit hash of the origin (x, y as int16 little-endian) followed by the cells in
  /// world order (rows from origin_y up, columns from origin_x, two cells per byte, first cell
  /// in the low nibble): independent of the physical rotation of the torus.
  uint32_t hash() const;

  // ---- for the core algorithms (sonar rays, VFH) ----
  /// Physical column of world column x (x inside the window).
  uint8_t phys_x(int16_t x) const {
    const uint16_t v = static_cast<uint16_t>(static_cast<uint16_t>(x - ox_) + px0_);
    return static_cast<uint8_t>(v >= w_ ? v - w_ : v);
  }
  /// Physical row of world row y (y inside the window).
  uint8_t phys_y(int16_t y) const {
    const uint16_t v = static_cast<uint16_t>(static_cast<uint16_t>(y - oy_) + py0_);
    return static_cast<uint8_t>(v >= h_ ? v - h_ : v);
  }
  uint8_t* row(uint8_t py) { return cells_ + static_cast<uint16_t>(py) * stride_; }  ///< row start
  const uint8_t* row(uint8_t py) const { return cells_ + static_cast<uint16_t>(py) * stride_; }
  uint8_t stride() const { return stride_; }  ///< bytes per row (W/2)
  /// World x (mm) of the window's left edge minus kRayMarginCells cells: the base of the 16-bit
  /// window-relative millimetre coordinates used by the sonar update.
  int32_t base_x_mm() const { return base_x_mm_; }
  int32_t base_y_mm() const { return base_y_mm_; }
  /// Window width and height in mm (W * cell_mm, < 65536 by the grid_config budget).
  uint16_t width_mm() const { return static_cast<uint16_t>(w_ * kGridCellMm); }
  uint16_t height_mm() const { return static_cast<uint16_t>(h_ * kGridCellMm); }

 private:
  uint8_t get_phys(uint8_t px, uint8_t py) const;
  void set_phys(uint8_t px, uint8_t py, uint8_t code);
  bool evict_column(bool left, StripSink sink, void* ctx, Status& st);
  bool evict_row(bool bottom, StripSink sink, void* ctx, Status& st);
  void update_base();

  uint8_t* cells_;
  uint8_t w_, h_, stride_;
  uint8_t px0_, py0_;  ///< physical column/row of world (ox_, oy_)
  int16_t ox_, oy_;
  uint16_t decay_clock_;
  uint16_t decay_period_;
  int32_t base_x_mm_, base_y_mm_;
};

/// A window of W x H cells that owns its bytes (W*H/2) and is used through view().
template <uint8_t W, uint8_t H>
class Grid {
  static_assert(W % 2 == 0 && H % 2 == 0 && W >= 4 && H >= 4, "Grid<W,H>: even sizes >= 4");
  static_assert(W <= kGridMaxEdge && H <= kGridMaxEdge, "Grid<W,H>: sizes <= 254");

 public:
  static constexpr uint16_t kBytes = static_cast<uint16_t>(W / 2u * H);  ///< cell storage
  /// A cleared window with its origin at world cell (origin_x, origin_y).
  explicit Grid(int16_t origin_x = 0, int16_t origin_y = 0)
      : cells_(), view_(cells_, W, H, origin_x, origin_y) {}
  Grid(const Grid&) = delete;
  Grid& operator=(const Grid&) = delete;
  GridView& view() { return view_; }  ///< the size-free handle
  const GridView& view() const { return view_; }
  const uint8_t* raw() const { return cells_; }  ///< physical bytes (tests, golden dumps)

 private:
  uint8_t cells_[kBytes];
  GridView view_;
};

/// The board's configured window.
using BoardGrid = Grid<kGridW, kGridH>;

}  // namespace hm

// Re-entered area: the firmware clears a re-entering row/column to "never observed" and does
// not wait for the bridge: the bridge owns the global map and may send the area back as strips
// (restore_strip), but the link can be down or slow and the robot must keep mapping. Unknown
// cells are what the sonar update needs anyway (the first pass-through makes them free, the
// first hit makes them count +I), so a late restore only fills cells the robot has not seen
// again; newer observations are never overwritten.
// Toroidal indexing with a physical origin (px0_, py0_) rather than power-of-two masks: the
// sonar walker never computes an index per cell (it steps a nibble pointer and handles the one
// possible wrap per axis as an event), so W and H may be any even size, which lets the
// ATmega2560 hold 96 x 96 (4.5 KB) or more instead of the 64 x 64 a mask would round down to.
