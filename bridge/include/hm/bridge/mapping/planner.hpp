/// @file
/// Path planning on an obstacle-inflated grid: inflation by the robot radius, A* (8-connected,
/// octile costs, no corner cutting), a Dijkstra distance field with the same move rules (used to
/// rank frontiers by path cost), and path simplification to a few waypoints.
#pragma once
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "hm/bridge/mapping/cell.hpp"

namespace hm::mapping {

/// Traversability grid over the same cells as a class grid: blocked[i] != 0 means the robot's
/// centre may not enter local cell i. Cells outside are blocked.
struct PlannerGrid {
  int32_t width = 0;
  int32_t height = 0;
  int32_t origin_x = 0;
  int32_t origin_y = 0;
  std::vector<uint8_t> blocked;

  /// True when global cell c is inside and not blocked.
  bool free(Cell c) const {
    const int32_t x = c.x - origin_x;
    const int32_t y = c.y - origin_y;
    return x >= 0 && y >= 0 && x < width && y < height &&
           blocked[size_t(int64_t(y) * width + x)] == 0;
  }
};

/// Builds the planner grid: Occupied cells, and every cell whose centre is within radius_cells
/// (cell units, >= 0) of an Occupied cell's centre, are blocked; Unknown cells are blocked too
/// when unknown_blocked is true.
PlannerGrid make_inflated_grid(const ClassGridView& grid, double radius_cells,
                               bool unknown_blocked);

/// Cost of one move: 1 for a side step, sqrt(2) for a diagonal (cells).
double move_cost(int32_t dx, int32_t dy);

/// A* from start to goal (global cells), 8-connected, diagonal moves only when both side cells are
/// free. The start cell is always allowed (the robot may stand inside an inflated zone). Returns
/// the cell sequence start..goal, or nullopt when goal is blocked or unreachable. path_cost_cells
/// (optional) receives the path length in cells.
std::optional<std::vector<Cell>> plan_astar(const PlannerGrid& grid, Cell start, Cell goal,
                                            double* path_cost_cells = nullptr);

/// Dijkstra distance (cells) from start to every local cell under the same move rules as
/// plan_astar; unreachable cells get +infinity. Index = local row-major index.
std::vector<double> dijkstra_distances(const PlannerGrid& grid, Cell start);

/// Simplifies a path: keeps a cell only when the straight segment from the last kept cell to the
/// next cell would cross a blocked cell (supercover line test), then drops the start. Returns at
/// most max_waypoints cells (the first ones; the last kept cell is the goal when all fit).
std::vector<Cell> simplify_path(const PlannerGrid& grid, const std::vector<Cell>& path,
                                std::size_t max_waypoints);

/// True when every cell after a that the straight segment between the centres of a and b touches
/// is free (a itself is not tested: the robot may stand in an inflated zone).
bool line_of_sight(const PlannerGrid& grid, Cell a, Cell b);

}  // namespace hm::mapping
