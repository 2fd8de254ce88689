/// @file
/// What a sonar ring can see on the map: fans of precomputed rays (cell offsets, cast once), a
/// sight test per cell (a beam passes Free cells that are not in a gap narrower than a minimum
/// width: a one-cell leak in a mapped wall is not a window), and the "looked at" record of how
/// closely each cell has been seen from the robot.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hm/bridge/mapping/cell.hpp"
#include "hm/bridge/mapping/cell_layer.hpp"

namespace hm::mapping {

/// One cell along a ray: offset from the ray's origin cell (cells) and distance between the cell
/// centres (cells).
struct RayStep {
  int16_t dx = 0;
  int16_t dy = 0;
  float dist_cells = 0.0f;
};

/// Rays from a cell centre to n_rays points evenly spread on a circle of range_cells: every cell
/// each segment touches (supercover; at an exact corner both side cells), in order of distance,
/// the origin excluded. Built once; casting a ray is then table lookups only.
class RayFan {
 public:
  /// An empty fan.
  RayFan() = default;
  /// Builds the fan (range_cells >= 1, n_rays >= 1).
  RayFan(int32_t range_cells, int32_t n_rays);
  /// Number of rays.
  int32_t ray_count() const { return int32_t(first_.size()) - 1; }
  /// Range the fan was built for (cells).
  int32_t range_cells() const { return range_cells_; }
  /// Steps of ray k: [begin(k), end(k)).
  const RayStep* begin(int32_t k) const { return steps_.data() + first_[size_t(k)]; }
  const RayStep* end(int32_t k) const { return steps_.data() + first_[size_t(k) + 1]; }
  /// Direction of ray k (rad, CCW from +x, in [-pi, pi]).
  double angle_rad(int32_t k) const { return angle_rad_[size_t(k)]; }

 private:
  int32_t range_cells_ = 0;
  std::vector<RayStep> steps_;
  std::vector<size_t> first_{0};
  std::vector<double> angle_rad_;
};

/// What a beam does at a cell.
enum class Sight : uint8_t {
  Clear,    ///< Free, not in a narrow gap: the beam passes
  Unknown,  ///< Unknown, not in a narrow gap: the beam may pass a short run of these
  Blocked,  ///< Occupied, outside the grid, or in a gap narrower than the minimum
};

/// Sight test on a class grid, memoised per cell until the next reset(). A cell blocks a beam when
/// it is Occupied, or when a pair of Occupied cells on opposite sides of it, along one of the four
/// grid axes (x, y and both diagonals), leaves a gap narrower than min_gap_cells. A ray may cross
/// at most max_unknown_run Unknown cells in a row (speckle and the gaps between beams), not an
/// unknown region.
class SightGrid {
 public:
  /// Starts over on grid (kept by pointer: valid until the map grows); min_gap_cells > 0,
  /// max_unknown_run >= 0.
  void reset(const ClassGridView& grid, double min_gap_cells, int32_t max_unknown_run);
  /// The sight class of local cell (x, y) (Blocked outside the grid).
  Sight at(int32_t x, int32_t y);
  /// Longest run of Unknown cells a ray may cross.
  int32_t max_unknown_run() const { return max_unknown_run_; }
  /// The grid given to reset().
  const ClassGridView& grid() const { return grid_; }

 private:
  Sight compute(int32_t x, int32_t y) const;

  ClassGridView grid_{};
  double min_gap_cells_ = 1.0;
  int32_t max_unknown_run_ = 0;
  std::vector<uint8_t> memo_;  ///< 0 not computed, else 1 + Sight
};

/// Walks a ray: call step(x, y) for each cell in order; returns false when the ray stops there
/// (the cell is then not passed). Cells a ray passes: Clear ones, and Unknown ones in runs of at
/// most sight.max_unknown_run().
class RayWalk {
 public:
  /// Starts a walk on sight.
  explicit RayWalk(SightGrid& sight) : sight_(sight) {}
  /// The sight of local cell (x, y), or Blocked when the ray cannot go on through it.
  Sight step(int32_t x, int32_t y) {
    const Sight s = sight_.at(x, y);
    if (s == Sight::Unknown && ++run_ > sight_.max_unknown_run()) return Sight::Blocked;
    if (s == Sight::Clear) run_ = 0;
    return s;
  }

 private:
  SightGrid& sight_;
  int32_t run_ = 0;
};

/// The sonar ring as the explorer sees it: axes every spacing_rad starting at the heading, each
/// seeing half_angle_rad either side.
struct SonarRing {
  int32_t count = 8;                 ///< sensors
  double spacing_rad = 0.785398;     ///< 45 deg between axes
  double half_angle_rad = 0.261799;  ///< 15 deg: half the HC-SR04's 30 deg cone
};

/// Records how closely cells were looked at: from the robot's cell, every ray of fan that lies in
/// a cone of ring (robot heading heading_rad; count 0 = all rays) is walked until a Blocked cell
/// or more than max_unknown_run Unknown cells in a row; each Free or Unknown cell met (the first
/// one that stops the ray included) gets looked[cell] = min(looked[cell], distance in whole cells).
/// looked must be aligned with the grid.
void mark_looked(SightGrid& sight, const RayFan& fan, Cell robot, double heading_rad,
                 const SonarRing& ring, int32_t max_unknown_run, CellLayer<uint8_t>& looked);

}  // namespace hm::mapping
