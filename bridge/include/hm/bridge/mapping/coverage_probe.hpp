/// @file
/// Coverage over time, cheaply: the observable Free truth cells (the set score_map counts, see
/// accuracy.hpp) are found once, grouped by the estimate cell holding their centre; each call then
/// looks up those estimate cells only. For a simulator that wants coverage every few seconds.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "hm/bridge/mapping/accuracy.hpp"
#include "hm/bridge/mapping/global_map.hpp"

namespace hm::mapping {

/// Fraction of the observable Free truth cells whose estimate is known.
class CoverageProbe {
 public:
  /// Prepares the probe for estimates with estimate_resolution_m metre cells (cell (0, 0) at the
  /// world origin) and a robot starting at start (world m); a start outside truth's Free cells
  /// gives a probe that always answers 0.
  CoverageProbe(const TruthGrid& truth, double estimate_resolution_m, Point2 start);
  /// score_map(map, truth, start).coverage, in O(observable estimate cells).
  double coverage(const GlobalMap& map) const;
  /// Observable Free truth cells.
  int64_t observable_free() const { return total_; }

 private:
  std::vector<std::pair<Cell, uint32_t>> cells_;  ///< estimate cell, truth cells it holds
  int64_t total_ = 0;
};

}  // namespace hm::mapping
