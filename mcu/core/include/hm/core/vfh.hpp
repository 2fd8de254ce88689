/// @file
/// VFH / VFH+ steering on the HIMM window, integer only.
///
/// 1. Polar histogram over the VFH active region: the (2R+1)^2 cells centred on the robot's cell
///    (R = kVfhRadiusCells). Each cell with count c > 0 adds m = (c^2 (a - b d)) >> kVfhMagShift
///    to the sector holding the direction from the robot cell's centre to the cell's centre
///    (d in cells; a, b from grid_config.hpp; kVfhSectors sectors, sector k covering
///    [k, k+1) * 65536 / n bam). Sector and (a - b d) per cell come from a flash table built at
///    compile time, so the loop costs no atan2/sqrt.
/// 2. Smoothing: h'_k = sum over |j| <= l of (l + 1 - |j|) h_{k+j} (VFH weights without the
///    1/(2l+1) normalisation: thresholds are in these units). Primary entries saturate at
///    65535 / (l+1)^2 so that the smoothed sums are exact in 16 bits.
/// 3. VFH+ binary histogram with hysteresis: blocked above tau_high, free below tau_low, else
///    as on the previous evaluation.
/// 4. Valleys = runs of free sectors. Wide valleys (>= s_max sectors) offer the two sectors
///    s_max/2 inside their borders and the target sector if it lies in them; narrow ones offer
///    their centre. The candidate with the least mu_target*|c-target| + mu_current*|c-heading|
///    + mu_previous*|c-previous| (sector distances) wins.
/// 5. Speed: v = v_max * (h_m - min(h'_heading, h_m)) / h_m with h_m = 2^h_m_shift.
#pragma once
#include <stdint.h>

#include "hm/core/fixed.hpp"
#include "hm/core/grid.hpp"
#include "hm/core/grid_config.hpp"
#include "hm/core/status.hpp"

namespace hm {

constexpr uint8_t kVfhMagShift = HM_CFG_VFH_MAG_SHIFT;
/// Width of the VFH cell table: dx in [-(R+1), R+1] (the extra column keeps the region loop
/// byte-aligned; its weight is 0).
constexpr uint8_t kVfhTableW = static_cast<uint8_t>(2 * kVfhRadiusCells + 3);
constexpr uint8_t kVfhTableH = static_cast<uint8_t>(2 * kVfhRadiusCells + 1);
static_assert(static_cast<uint32_t>(kGridCeiling) * kGridCeiling * kVfhA <= 65535u,
              "VFH cell magnitude must fit 16 bits");

/// Runtime VFH tuning (defaults: kDefaultVfhParams).
struct VfhParams {
  uint16_t tau_low;   ///< smoothed density below which a sector becomes free
  uint16_t tau_high;  ///< smoothed density above which a sector becomes blocked
  uint8_t s_max;      ///< wide-valley width, sectors (VFH: 18 of 72)
  uint8_t mu_target;  ///< VFH+ cost weights (5, 2, 2)
  uint8_t mu_current;
  uint8_t mu_previous;
  uint16_t v_max_mm_s;  ///< speed with nothing ahead
  uint8_t h_m_shift;    ///< speed falls to 0 when the density ahead reaches 2^h_m_shift (0..15)
};

/// Defaults. Scale (mega2560 values, l = 2): one certain cell (count 14) 0.5 m away adds ~1800 to
/// its sector, ~5400 to its smoothed sector, ~3600 one sector away and ~1800 two away; so
/// tau_high = 4000 blocks its own sector (a wall, several cells per sector, a few more) and
/// tau_low = 2000 frees a sector only with nothing certain within +-1. Boards with other a, b, l
/// set HM_CFG_VFH_TAU_LOW/HIGH.
constexpr VfhParams kDefaultVfhParams = {HM_CFG_VFH_TAU_LOW,
                                         HM_CFG_VFH_TAU_HIGH,
                                         static_cast<uint8_t>(kVfhSectors / 4),
                                         5,
                                         2,
                                         2,
                                         300,
                                         15};

/// Outcome of one evaluation.
struct VfhResult {
  bam16_t steer_bam;       ///< world direction to steer toward
  uint16_t speed_mm_s;     ///< commanded speed after the obstacle reduction
  uint8_t sector;          ///< chosen sector
  uint16_t density_ahead;  ///< smoothed density in the current heading's sector
};

/// VFH state: histograms of the last evaluation and the VFH+ memory (binary histogram, one bit per
/// sector, last choice). RAM: 4 * kVfhSectors + 4 * l + ceil(kVfhSectors / 8) + 2 bytes (an
/// evaluation also uses 2 * (kVfhSectors + l) bytes of stack).
class Vfh {
 public:
  Vfh();
  /// Evaluates VFH around robot cell (robot_x, robot_y) (world cells) toward world direction
  /// @p target_bam with the robot heading @p heading_bam. Returns Ok with @p out filled, Full
  /// when every sector is blocked (out: speed 0, steer = heading), OutOfWindow when the active
  /// region (robot +- R+1 cells) is not inside the window (out untouched).
  Status evaluate(const GridView& grid, int16_t robot_x, int16_t robot_y, bam16_t target_bam,
                  bam16_t heading_bam, const VfhParams& params, VfhResult& out);
  /// Primary polar histogram of the last evaluation (kVfhSectors entries).
  const uint16_t* histogram() const { return hist_ + kVfhSmoothL; }
  /// Smoothed histogram of the last evaluation.
  const uint16_t* smoothed() const { return smooth_; }
  /// True when sector @p k was blocked in the last evaluation.
  bool blocked(uint8_t k) const {
    return (static_cast<unsigned>(blocked_[k >> 3u]) & (1u << (k & 7u))) != 0;
  }
  /// Forgets the hysteresis memory and the previous direction.
  void reset();

 private:
  void build_histogram(const GridView& grid, int16_t robot_x, int16_t robot_y);
  void smooth();
  uint16_t hist_[kVfhSectors + 2 * kVfhSmoothL];  ///< h[k] at [l + k], l wrapped copies each side
  uint16_t smooth_[kVfhSectors];
  uint8_t blocked_[(kVfhSectors + 7u) / 8u];  ///< VFH+ binary histogram, bit k set = k blocked
  uint8_t prev_sector_;
  bool has_prev_;
};

/// Sector (0..kVfhSectors-1) holding world direction @p angle_bam.
inline uint8_t vfh_sector_of(bam16_t angle_bam) {
  return static_cast<uint8_t>((static_cast<uint32_t>(angle_bam) * kVfhSectors) >> 16);
}
/// Centre direction of sector @p k.
inline bam16_t vfh_sector_center(uint8_t k) {
  return static_cast<bam16_t>((static_cast<uint32_t>(2u * k + 1u) * 32768u) / kVfhSectors);
}
/// Table entry of the VFH region: sector and (a - b d) weight of the cell at (dx, dy) from the
/// robot cell, |dx| <= R+1, |dy| <= R (weight 0 outside the region and at the robot cell).
void vfh_cell_entry(int8_t dx, int8_t dy, uint8_t& sector, uint8_t& weight);

}  // namespace hm
