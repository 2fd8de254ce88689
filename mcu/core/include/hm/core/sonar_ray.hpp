/// @file
/// HIMM sonar update: one reading becomes one (or a few, across the beam cone) integer
/// Bresenham rays in the grid window. Cells before the hit are decremented, the hit cell is
/// incremented; a no-echo reading only clears up to the free-range limit. Readings outside the
/// sensor's range or flagged invalid are rejected, counted and never written.
///
/// Geometry: robot pose in world millimetres (x, y; heading CCW from +x in binary angle), the
/// sonar mounted at (x_mm, y_mm) in the robot frame (x forward, y left) looking along angle_bam
/// relative to the heading. The ray runs from the cell holding the sensor to the cell holding
/// the range point; cell i covers [i*cell_mm, (i+1)*cell_mm). The walk is clipped at the window
/// edge (cells outside are never written; a clipped hit is not incremented).
///
/// Line rule (what tests/grid checks against an independent walker): with dM = |major delta|,
/// dm = |minor delta| (major = x when |dx| >= |dy|), cell k (k = 0..dM) sits at major offset
/// k and minor offset floor((k * dm + floor(dM / 2)) / dM), signs applied per axis.
#pragma once
#include <stdint.h>

#include "hm/core/fixed.hpp"
#include "hm/core/grid.hpp"
#include "hm/core/grid_config.hpp"
#include "hm/core/status.hpp"

namespace hm {

/// Robot pose for mapping: world position in mm and heading (CCW from world +x).
struct PoseMm {
  int32_t x_mm;
  int32_t y_mm;
  bam16_t heading_bam;
};

/// Where a sonar sits on the robot: offset in the robot frame (x forward, y left), mm, and the
/// direction of its acoustic axis relative to the robot heading (with its cos/sin, so that a
/// reading costs no trigonometry: build it with make_sonar_mount()).
struct SonarMount {
  int16_t x_mm;
  int16_t y_mm;
  bam16_t angle_bam;
  int16_t cos_q15;  ///< cos_q15(angle_bam)
  int16_t sin_q15;  ///< sin_q15(angle_bam)
};

/// A mount at (x_mm, y_mm) in the robot frame looking along @p angle_bam.
SonarMount make_sonar_mount(int16_t x_mm, int16_t y_mm, bam16_t angle_bam);

/// A pose with the cos/sin of its heading, computed once and shared by every reading taken at
/// that pose (build it with make_pose_frame()).
struct PoseFrame {
  PoseMm pose;
  int16_t cos_q15;
  int16_t sin_q15;
};

/// @p pose with its heading's cos/sin.
PoseFrame make_pose_frame(const PoseMm& pose);

/// One reading: status Ok with the echo range, NoEcho for a timeout (range ignored); any other
/// status marks the reading invalid.
struct RangeSample {
  uint16_t range_mm;
  Status status;
};

/// Sensor model: accepted range, no-echo clearing limit and the beam-cone rays.
struct SonarModel {
  uint16_t min_range_mm;   ///< shorter echoes are rejected (BelowMinRange)
  uint16_t max_range_mm;   ///< longer echoes are rejected (AboveMaxRange), <= 250 cells
  uint16_t free_range_mm;  ///< a no-echo reading clears up to here (0 = clears nothing)
  uint8_t cone_rays;       ///< rays per reading, 1..9, spread symmetrically about the axis
  bam16_t cone_step_bam;   ///< angle between neighbouring rays
};

/// The board's sensor model (grid_config.hpp values).
constexpr SonarModel kDefaultSonarModel = {
    kHimmMinRangeMm, kHimmMaxRangeMm, kHimmFreeRangeMm, kHimmConeRays,
    static_cast<bam16_t>(
        kHimmConeRays > 1 ? (2u * kHimmConeHalfDeg * 65536u / 360u) / (kHimmConeRays - 1u) : 0u)};

/// Counters of what sonar_update did with the readings it was given.
struct SonarStats {
  uint16_t hits;           ///< echo readings applied
  uint16_t no_echo;        ///< timeouts applied as free-space clears
  uint16_t below_min;      ///< rejected: shorter than min_range_mm
  uint16_t above_max;      ///< rejected: longer than max_range_mm
  uint16_t invalid;        ///< rejected: flagged invalid
  uint16_t out_of_window;  ///< rejected: sensor outside the window
  uint32_t cells;          ///< cells written in total
};

/// What the last cell of a ray gets.
enum class RayEnd : uint8_t {
  Hit,   ///< decrement all cells but the last, increment the last
  Free,  ///< decrement every cell including the last
};

/// Walks the ray from world cell (x0, y0) to (x1, y1) under the line rule above and applies the
/// HIMM update. |x1 - x0| and |y1 - y0| must be <= 255 (else Invalid, nothing written); a start
/// outside the window gives OutOfWindow. @p cells_out (may be null) receives the number of cells
/// written. Returns Ok otherwise.
Status ray_update(GridView& grid, int16_t x0, int16_t y0, int16_t x1, int16_t y1, RayEnd end,
                  uint16_t* cells_out);

/// Applies one sonar reading taken at robot pose @p frame by the sonar at @p mount. Returns Ok
/// when applied (an echo, or a no-echo clear), BelowMinRange / AboveMaxRange / Invalid for
/// rejected readings or a bad model, OutOfWindow when the sensor lies outside the window
/// (nothing written). Every outcome is counted in @p stats.
/// Ray directions: with one ray, the mount's cos/sin rotated by the heading's (no trig call);
/// with several, cos_q15/sin_q15 of heading + mount angle + offset for each ray.
Status sonar_update(GridView& grid, const PoseFrame& frame, const SonarMount& mount,
                    const RangeSample& reading, const SonarModel& model, SonarStats& stats);

/// World cell holding world coordinate @p v_mm (floor division by kGridCellMm).
int16_t cell_of_mm(int32_t v_mm);
/// floor(u_mm / kGridCellMm) for 0 <= u_mm <= kRayRelMaxMm by the reciprocal multiply the sonar
/// update uses (no division); exact over that domain.
uint16_t cell_of_rel_mm(uint16_t u_mm);

/// round(a * b_q15 / 32768) with halves rounded up, for 16-bit operands (a fast local variant
/// of mul_q15 for the ray geometry; |a| <= 32767).
inline int16_t mul_q15_i16(int16_t a, int16_t b_q15) {
  const int32_t p = static_cast<int32_t>(a) * b_q15 + 0x4000;
  return static_cast<int16_t>(static_cast<int32_t>(static_cast<uint32_t>(p) << 1) >> 16);
}

}  // namespace hm
