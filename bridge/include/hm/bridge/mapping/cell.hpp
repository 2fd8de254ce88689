/// @file
/// Basic types shared by the bridge's mapping, exploration and export code: global cell
/// coordinates, the three-way cell class and a size-free view of a class grid (points and poses are
/// hm::geo's).
#pragma once
#include <cstdint>

#include "hm/bridge/geometry/geometry.hpp"

namespace hm::mapping {

/// A global cell coordinate. Cell (x, y) covers world [x*res, (x+1)*res) x [y*res, (y+1)*res) in
/// metres, so cell (0, 0) has its lower-left corner at the world origin. y grows upwards.
struct Cell {
  int32_t x = 0;
  int32_t y = 0;
};

/// Cells compare equal when both coordinates match.
inline bool operator==(const Cell& a, const Cell& b) {
  return a.x == b.x && a.y == b.y;
}
/// Cells differ when either coordinate differs.
inline bool operator!=(const Cell& a, const Cell& b) {
  return !(a == b);
}
/// Row-major order (y first, then x): the canonical order of frontier cells.
inline bool operator<(const Cell& a, const Cell& b) {
  return a.y < b.y || (a.y == b.y && a.x < b.x);
}

/// Three-way classification of a map cell (values are stored in class grids as uint8_t).
enum class CellClass : uint8_t {
  Unknown = 0,
  Free = 1,
  Occupied = 2,
};

/// Read-only, size-free view of a dense class grid (one CellClass byte per cell, row-major, row 0 =
/// lowest y). Local cell (lx, ly) is global cell (origin_x + lx, origin_y + ly). Cells outside the
/// view are Unknown.
struct ClassGridView {
  const uint8_t* cells = nullptr;  ///< width*height bytes
  int32_t width = 0;               ///< cells along x
  int32_t height = 0;              ///< cells along y
  int32_t origin_x = 0;            ///< global x of local column 0
  int32_t origin_y = 0;            ///< global y of local row 0

  /// True when global cell c lies inside the view.
  bool contains(Cell c) const {
    return c.x >= origin_x && c.y >= origin_y && c.x < origin_x + width && c.y < origin_y + height;
  }
  /// Class of global cell c; Unknown outside the view.
  CellClass at(Cell c) const {
    if (!contains(c)) {
      return CellClass::Unknown;
    }
    return static_cast<CellClass>(cells[index_of(c)]);
  }
  /// Row-major local index of global cell c (c must be inside the view).
  int64_t index_of(Cell c) const { return int64_t(c.y - origin_y) * width + (c.x - origin_x); }
};

using geo::Point2;  ///< planar point in world metres (geometry.hpp)
using geo::Pose2;   ///< planar pose in world metres and radians (geometry.hpp)

}  // namespace hm::mapping
