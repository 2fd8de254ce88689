/// @file
/// Lining up with narrow passages. The firmware steers by VFH on its HIMM window, which blocks
/// about 15 degrees either side of each certain cell: a 0.6 m door seen at a slant from 0.5 m
/// leaves no free valley, so a robot sent through it diagonally drives past it, turns and tries
/// again. A path that crosses a passage narrower than a limit (a door, the gap between two
/// obstacles) therefore gets a staging waypoint on the passage's axis, in front of its narrowest
/// cell, and then that cell: the robot reaches the passage head-on, where the gap is widest.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hm/bridge/mapping/cell.hpp"
#include "hm/bridge/mapping/planner.hpp"

namespace hm::mapping {

/// Passage staging parameters (cells).
struct PassageParams {
  double narrow_width_cells = 20.0;  ///< passages narrower than this (obstacle centre to centre)
  double stage_cells = 8.0;          ///< staging point this far before the narrowest cell
  double aligned_cells = 2.0;        ///< a robot this close to the axis needs no staging point
};

/// Where a path should line up with the first narrow passage it crosses.
struct PassageStage {
  bool valid = false;
  std::size_t narrow_index = 0;  ///< index of the narrowest path cell of the passage
  Cell stage{};                  ///< staging cell on the axis, before the passage
};

/// Finds the first narrow passage along path (global cells, start first) on obstacles (the grid
/// the clearance field was computed on; clearance in kStepCost units per cell, planner_field.hpp):
/// the narrowest cell of the first run of cells whose clearance is under half the width limit,
/// with Occupied cells on two opposite sides (jambs). The axis is perpendicular to the jambs; the
/// staging cell lies stage_cells before the passage on the side the path comes from, must be free
/// on grid and in straight sight of the path's start. Invalid when there is no such passage, the
/// staging cell fails those tests, or the start is already on the axis between it and the passage.
PassageStage find_passage_stage(const ClassGridView& obstacles,
                                const std::vector<uint8_t>& clearance, const PlannerGrid& grid,
                                const std::vector<Cell>& path, const PassageParams& p);

}  // namespace hm::mapping
