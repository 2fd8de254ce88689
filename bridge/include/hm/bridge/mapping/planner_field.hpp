/// @file
/// Costed planning for exploration: the clearance of every cell (chamfer distance to the nearest
/// Occupied cell), a traversability grid cut from it at a chosen radius with a soft penalty band
/// beyond, an escape corridor for a robot standing inside the blocked band, and a Dijkstra search
/// on integer costs (a bucket queue) that hands out cells in increasing cost so that the caller can
/// stop as soon as its question is answered.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hm/bridge/mapping/cell.hpp"
#include "hm/bridge/mapping/planner.hpp"

namespace hm::mapping {

/// Path cost units: a side step costs kStepCost, a diagonal step kDiagCost (about 10 * sqrt 2).
constexpr uint32_t kStepCost = 10;
constexpr uint32_t kDiagCost = 14;
/// Cost of a cell the search has not reached.
constexpr uint32_t kUnreached = 0xFFFFFFFFu;

/// Fills out (resized to width * height) with the clearance of every local cell of grid: the
/// chamfer distance (kStepCost per side step, kDiagCost per diagonal) from its centre to the
/// nearest Occupied cell's centre, saturated at 255 (25.5 cells). Occupied cells get 0; cells
/// outside the grid are not obstacles. Two passes over the grid, no square roots.
void clearance_field(const ClassGridView& grid, std::vector<uint8_t>& out);

/// How a cost grid is cut from the clearance (radii in cells from an Occupied cell's centre).
struct CostParams {
  double blocked_radius_cells = 2.5;  ///< cells with clearance <= this are blocked
  double soft_radius_cells = 5.5;  ///< cells with clearance below this (and not blocked) cost more
  uint8_t soft_penalty = 10;       ///< extra cost units for entering a cell at the blocked edge,
                                   ///< falling linearly to 0 at soft_radius_cells
  bool unknown_blocked = true;     ///< Unknown cells are blocked (drive only on seen-free space)
};

/// A traversability grid plus the extra cost units of entering each local cell.
struct CostGrid {
  PlannerGrid grid;
  std::vector<uint8_t> penalty;
};

/// Builds out from the class grid and its clearance field (same geometry).
void make_cost_grid(const ClassGridView& cls, const std::vector<uint8_t>& clearance,
                    const CostParams& p, CostGrid& out);

/// When start (global cell) is blocked in g, unblocks the shortest 8-connected corridor of
/// non-Occupied, non-Unknown cells from start to the nearest unblocked cell at most max_steps steps
/// away, at the highest penalty. Returns true when start was free or a corridor was carved.
bool carve_escape(const ClassGridView& cls, Cell start, int32_t max_steps, CostGrid& g);

/// Simplifies a path found on g (start first) to at most max_waypoints cells, the start dropped:
/// a cell is skipped when the straight segment from the last kept cell to the next one touches only
/// free cells no costlier than the costliest cell of the path between them, so a shortcut never
/// runs closer to obstacles than the path itself did there (past a door's jamb, say). The last
/// kept cell is the goal when all fit; an empty path or one of one cell gives no waypoint.
std::vector<Cell> simplify_costed(const CostGrid& g, const std::vector<Cell>& path,
                                  std::size_t max_waypoints);

/// Dijkstra from one cell on a CostGrid: 8-connected moves, diagonals only when both side cells are
/// free, the start cell always allowed, the cost of a move its step cost plus the entered cell's
/// penalty. Cells come out of next() in non-decreasing cost. The grid must outlive the search.
class DistanceField {
 public:
  /// Starts a search from start (global cell); a start outside the grid gives an empty search.
  void reset(const CostGrid& g, Cell start);
  /// Settles the next cell: its local index and cost (units). False when no cell is left.
  bool next(int64_t& index, uint32_t& cost);
  /// Settles every cell left.
  void finish();
  /// Cost (units) of a settled local cell; kUnreached when not settled (yet).
  uint32_t cost(int64_t index) const {
    return settled_[size_t(index)] != 0 ? cost_[size_t(index)] : kUnreached;
  }
  /// Global cells from the start to settled local cell index (both included); empty otherwise.
  std::vector<Cell> path_to(int64_t index) const;

 private:
  void relax(int64_t from, uint32_t c);

  const CostGrid* g_ = nullptr;
  int64_t start_ = -1;
  std::vector<uint32_t> cost_;
  std::vector<uint8_t> settled_;
  std::vector<uint8_t> parent_;  ///< direction index of the move into the cell; 8 = none
  std::vector<std::vector<int32_t>> buckets_;
  uint32_t cur_ = 0;
  size_t open_ = 0;
};

}  // namespace hm::mapping
