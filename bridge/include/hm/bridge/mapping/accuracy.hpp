/// @file
/// Map accuracy against a ground-truth occupancy grid, over the cells a robot could observe.
///
/// Observable cells: the truth-Free cells 4-connected (through truth-Free cells) to the truth cell
/// holding the start point, plus the truth-Occupied cells 8-adjacent to one of them (the wall
/// surfaces the robot can see). Everything is counted per truth cell; a truth cell is compared with
/// the estimate cell containing its centre.
///   coverage           = observable Free truth cells whose estimate is known / observable Free
///   accuracy           = observable cells whose known estimate matches the truth / observable
///                        cells with a known estimate
///   occupied_recall    = observable Occupied truth cells with an estimated Occupied cell within
///                        one estimate cell (3 x 3 block) / observable Occupied
///   occupied_precision = estimated Occupied cells with a truth-Occupied cell centre in their 3 x 3
///                        estimate-cell block / estimated Occupied cells
///   walls_as_free      = observable Occupied truth cells estimated Free / observable Occupied
/// A ratio with an empty denominator is 0.
#pragma once
#include <cstdint>
#include <vector>

#include "hm/bridge/mapping/cell.hpp"
#include "hm/bridge/mapping/global_map.hpp"

namespace hm::mapping {

/// Ground truth as a plain grid: one CellClass byte per cell, row-major, row 0 = lowest y; cell
/// (i, j) covers [origin_x_m + i*res, origin_x_m + (i+1)*res) x [origin_y_m + j*res, ...).
struct TruthGrid {
  int32_t width = 0;
  int32_t height = 0;
  double resolution_m = 0.01;
  double origin_x_m = 0.0;
  double origin_y_m = 0.0;
  std::vector<uint8_t> cells;
};

/// Scores and the counts behind them.
struct AccuracyResult {
  double coverage = 0.0;
  double accuracy = 0.0;
  double occupied_recall = 0.0;
  double occupied_precision = 0.0;
  double walls_as_free = 0.0;
  int64_t observable_free = 0;      ///< truth cells
  int64_t observable_occupied = 0;  ///< truth cells
  int64_t estimated_occupied = 0;   ///< estimate cells
};

/// Scores the estimate (class view with global cells of estimate_resolution_m metres, cell (0, 0)
/// at the world origin) against truth for a robot starting at start (world m). A start outside
/// truth's Free cells gives all-zero scores.
AccuracyResult score_map(const ClassGridView& estimate, double estimate_resolution_m,
                         const TruthGrid& truth, Point2 start);

/// Same, for a GlobalMap's class layer (the log-odds layer).
AccuracyResult score_map(const GlobalMap& map, const TruthGrid& truth, Point2 start);

/// Same, for a GlobalMap's HIMM counts layer (the firmware's map, GlobalMap::counts_class_view()).
AccuracyResult score_counts(const GlobalMap& map, const TruthGrid& truth, Point2 start);

}  // namespace hm::mapping
