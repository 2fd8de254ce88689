/// @file
/// A per-cell layer that follows a GlobalMap's allocation: the explorer's memory (how closely each
/// frontier cell was looked at, how often a goal there was given up) keeps its values when the map
/// grows and shifts its origin.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hm/bridge/mapping/cell.hpp"

namespace hm::mapping {

/// Dense layer of T over the cells of a class grid view (local row-major, like the view).
template <typename T>
class CellLayer {
 public:
  /// Builds an empty layer whose cells read as fill.
  explicit CellLayer(T fill) : fill_(fill) {}

  /// Takes view's geometry (origin and size, cells). Cells inside both the old and the new extent
  /// keep their values; new cells get fill. O(cells) when the geometry changed, O(1) otherwise.
  void align(const ClassGridView& view) {
    if (view.width == width_ && view.height == height_ && view.origin_x == origin_x_ &&
        view.origin_y == origin_y_) {
      return;
    }
    std::vector<T> next(size_t(std::max(view.width, 0)) * size_t(std::max(view.height, 0)), fill_);
    const int32_t x0 = std::max(origin_x_, view.origin_x);
    const int32_t y0 = std::max(origin_y_, view.origin_y);
    const int32_t x1 = std::min(origin_x_ + width_, view.origin_x + view.width);
    const int32_t y1 = std::min(origin_y_ + height_, view.origin_y + view.height);
    for (int32_t y = y0; y < y1; ++y) {
      for (int32_t x = x0; x < x1; ++x) {
        next[size_t(int64_t(y - view.origin_y) * view.width + (x - view.origin_x))] =
            data_[size_t(int64_t(y - origin_y_) * width_ + (x - origin_x_))];
      }
    }
    data_.swap(next);
    width_ = view.width;
    height_ = view.height;
    origin_x_ = view.origin_x;
    origin_y_ = view.origin_y;
  }

  /// Value at global cell c; fill outside the extent.
  T get(Cell c) const {
    const int32_t x = c.x - origin_x_;
    const int32_t y = c.y - origin_y_;
    if (x < 0 || y < 0 || x >= width_ || y >= height_) {
      return fill_;
    }
    return data_[size_t(int64_t(y) * width_ + x)];
  }

  /// Mutable value at local index i (0 <= i < width * height of the last align()).
  T& at(int64_t i) { return data_[size_t(i)]; }
  /// Value at local index i.
  T at(int64_t i) const { return data_[size_t(i)]; }

 private:
  T fill_;
  int32_t width_ = 0;
  int32_t height_ = 0;
  int32_t origin_x_ = 0;
  int32_t origin_y_ = 0;
  std::vector<T> data_;
};

}  // namespace hm::mapping
