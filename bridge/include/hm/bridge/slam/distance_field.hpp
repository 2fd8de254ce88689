/// @file
/// DistanceField: the distance from every point of a rectangle to the nearest occupied cell of a
/// GlobalMap's log-odds layer, on a grid finer than the map's (each map cell split into
/// subdiv x subdiv field cells), with the map cell each distance was measured to. The scan matcher
/// scores sonar arcs against it (scan_matcher.hpp); it is built per match from the map as it was
/// before the match's own readings entered it. Exact Euclidean transform (Felzenszwalb and
/// Huttenlocher 2012), distances truncated at a maximum.
#pragma once
#include <cstdint>
#include <vector>

#include "hm/bridge/mapping/global_map.hpp"

namespace hm::slam {

/// Distance field over a rectangle. Not thread-safe.
class DistanceField {
 public:
  /// Distance (field cells) stored for "nothing within max_dist_m".
  static constexpr uint8_t kFar = 255;

  /// Builds the field over the world box [min_x_m, max_x_m] x [min_y_m, max_y_m] (grown to whole
  /// map cells) from the cells of map whose log-odds is at least occupied_logodds, at subdiv (1..4)
  /// field cells per map cell, distances truncated at max_dist_m (> 0; stored distances above it
  /// read kFar). Cells outside the map's allocation count as not occupied. Returns the number of
  /// occupied cells found.
  size_t build(const mapping::GlobalMap& map, double min_x_m, double min_y_m, double max_x_m,
               double max_y_m, int32_t subdiv, double occupied_logodds, double max_dist_m);

  int32_t width() const { return width_; }           ///< field cells along x
  int32_t height() const { return height_; }         ///< field cells along y
  double resolution_m() const { return res_m_; }     ///< field cell edge, m
  double origin_x_m() const { return origin_x_m_; }  ///< world x of the field's lower-left corner
  double origin_y_m() const { return origin_y_m_; }
  /// Largest stored distance in field cells (truncation).
  uint8_t max_cells() const { return max_cells_; }

  /// Row-major index of the field cell holding world point (x_m, y_m); -1 outside the field.
  int64_t index_of(double x_m, double y_m) const;
  /// Distance at field index i (0 <= i < width*height), in field cells rounded to the nearest, or
  /// kFar beyond the truncation.
  uint8_t cells_at(int64_t i) const { return dist_[size_t(i)]; }
  /// The raw distance array (width*height, row-major, row 0 at the lowest y).
  const uint8_t* data() const { return dist_.data(); }
  /// Distance (m) at world point (x_m, y_m), bilinear between field cell centres; the truncation
  /// distance outside the field. dx, dy (optional) receive its gradient (1/m * m).
  double distance_m(double x_m, double y_m, double* dx = nullptr, double* dy = nullptr) const;
  /// The occupied map cell nearest to field index i (valid only where cells_at(i) != kFar).
  mapping::Cell nearest_cell(int64_t i) const;

 private:
  int32_t width_ = 0;
  int32_t height_ = 0;
  int32_t subdiv_ = 1;
  double res_m_ = 0.05;
  double origin_x_m_ = 0.0;
  double origin_y_m_ = 0.0;
  int32_t cell_x0_ = 0;  ///< map cell of the field's lower-left corner
  int32_t cell_y0_ = 0;
  uint8_t max_cells_ = 0;
  std::vector<uint8_t> dist_;     ///< distance in field cells, kFar beyond max_cells_
  std::vector<int32_t> nearest_;  ///< field index of the nearest seed
  // scratch of the transform
  std::vector<double> f_, d_, z_;
  std::vector<int32_t> v_, arg_;
  std::vector<double> col_d_;
  std::vector<int32_t> col_arg_;
};

}  // namespace hm::slam
