/// @file
/// Frontier detection. A frontier cell is a Free cell with at least one Unknown 4-neighbour (cells
/// outside the grid count as Unknown); frontiers are the 8-connected components of frontier cells.
/// Three implementations that must agree exactly: a naive full scan (simplest code, the benchmark
/// baseline), an optimised full recomputation, and an incremental tracker that only revisits cells
/// near cells whose class changed.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hm/bridge/mapping/cell.hpp"

namespace hm::mapping {

/// One frontier in canonical form: cells in row-major order (operator< on Cell); frontier lists
/// are sorted by their first cell.
struct Frontier {
  std::vector<Cell> cells;
  double centroid_x_cells = 0.0;  ///< mean global cell x (cells, exact: from integer sums)
  double centroid_y_cells = 0.0;
};

/// Frontiers compare equal when their cell lists are equal.
bool operator==(const Frontier& a, const Frontier& b);

/// Simplest possible full scan (per-cell bounds-checked lookups, std::set based grouping).
/// Returns frontiers in canonical order.
std::vector<Frontier> detect_frontiers_naive(const ClassGridView& grid);

/// Optimised full recomputation (flat indices, one byte of scratch per cell). Returns frontiers in
/// canonical order.
std::vector<Frontier> detect_frontiers_full(const ClassGridView& grid);

/// Incremental frontier maintenance. After rebuild(grid), update(grid, changed) with the cells
/// whose class changed (in any order, repeats allowed) leaves frontiers() equal to
/// detect_frontiers_full(grid). Only cells within two cells of a changed cell and the components
/// touching them are revisited. A grid with another geometry (size or origin) triggers a rebuild.
class IncrementalFrontiers {
 public:
  /// Recomputes everything from grid.
  void rebuild(const ClassGridView& grid);
  /// Applies class changes at the given global cells (cells outside the grid are ignored).
  void update(const ClassGridView& grid, const std::vector<Cell>& changed);
  /// Current frontiers in canonical order.
  std::vector<Frontier> frontiers() const;
  /// Number of frontier cells.
  std::size_t frontier_cell_count() const { return cell_count_; }
  /// Number of frontiers (components).
  std::size_t frontier_count() const { return live_count_; }
  /// True when global cell c is a frontier cell.
  bool is_frontier(Cell c) const;

 private:
  bool frontier_at(int32_t lx, int32_t ly) const;
  void grow_component(int64_t seed, std::vector<int64_t>& stack);
  int32_t new_label();

  ClassGridView grid_{};
  std::vector<uint8_t> flag_;                ///< 1 = frontier cell
  std::vector<int32_t> label_;               ///< component label (0 = none)
  std::vector<std::vector<int64_t>> comps_;  ///< cells (local index) of each label; [0] unused
  std::vector<uint8_t> comp_mark_;
  std::vector<int32_t> free_labels_;
  std::size_t cell_count_ = 0;
  std::size_t live_count_ = 0;
};

}  // namespace hm::mapping
