/// @file
/// Compile-time configuration of the mapping core (HIMM grid, sonar rays, VFH). Every value can be
/// set by the board's hm_board_config.hpp (HM_CFG_* macros); the defaults below are the HIMM /
/// VFH published values. Budgets that follow from the values are static_asserted here, so a board
/// that asks for an impossible combination fails to compile with a message.
#pragma once
#include <stdint.h>

#include "hm/core/config.hpp"

// ---- grid --------------------------------------------------------------------------------------
/// Active window width and height in cells (even, 4..254). Window RAM = W * H / 2 bytes.
#ifndef HM_CFG_GRID_W
#define HM_CFG_GRID_W 80
#endif
#ifndef HM_CFG_GRID_H
#define HM_CFG_GRID_H 80
#endif
/// Longest strip (largest window edge) a GridView may have in this build; see kGridStripMaxCells.
#ifndef HM_CFG_GRID_STRIP_MAX_CELLS
#define HM_CFG_GRID_STRIP_MAX_CELLS 254
#endif
/// Cell edge in millimetres (HIMM/VFH: 100; 50 gives 80-cell rays over the HC-SR04's 4 m).
#ifndef HM_CFG_GRID_CELL_MM
#define HM_CFG_GRID_CELL_MM 50
#endif
/// Certainty count ceiling, 1..14 (HIMM 15 does not fit next to the "never observed" code; the
/// HandyBoard lab used 10).
#ifndef HM_CFG_GRID_CEILING
#define HM_CFG_GRID_CEILING 14
#endif
/// HIMM increment of the hit cell and decrement of the cells before it.
#ifndef HM_CFG_GRID_INC
#define HM_CFG_GRID_INC 3
#endif
#ifndef HM_CFG_GRID_DEC
#define HM_CFG_GRID_DEC 1
#endif
/// Clearing stops at a confidently occupied cell: a pass-through ray (an echo's cells before the
/// hit, or a no-echo clear) decrements the cells before the first one whose count is at least
/// this and nothing behind it (not the echo's cell either); the stop cell itself loses one count
/// to an echo's ray and nothing to a no-echo. 0 = off (published HIMM: the whole beam is
/// decremented). 7 = more than two echoes' worth of +3 (rationale: himm.hpp).
#ifndef HM_CFG_GRID_CLEAR_STOP
#define HM_CFG_GRID_CLEAR_STOP 7
#endif
/// Decay period in ticks (0 = off): every N calls of GridView::tick() each count drops by one.
#ifndef HM_CFG_GRID_DECAY_TICKS
#define HM_CFG_GRID_DECAY_TICKS 0
#endif
/// 1: apply the HIMM growth-rate operator (3x3) to every hit cell.
#ifndef HM_CFG_GRID_GRO
#define HM_CFG_GRID_GRO 0
#endif
/// GRO neighbour weight as a right shift: hit += (sum of the 8 neighbour counts) >> shift.
#ifndef HM_CFG_GRID_GRO_SHIFT
#define HM_CFG_GRID_GRO_SHIFT 1
#endif

// ---- sonar ray model (defaults: HC-SR04) -------------------------------------------------------
#ifndef HM_CFG_HIMM_MIN_RANGE_MM
#define HM_CFG_HIMM_MIN_RANGE_MM 20
#endif
#ifndef HM_CFG_HIMM_MAX_RANGE_MM
#define HM_CFG_HIMM_MAX_RANGE_MM 4000
#endif
/// A no-echo reading clears free space only up to this range (mm); it never increments.
#ifndef HM_CFG_HIMM_FREE_RANGE_MM
#define HM_CFG_HIMM_FREE_RANGE_MM 1500
#endif
/// Rays per reading across the beam cone (1 = acoustic axis only) and the cone half-angle.
#ifndef HM_CFG_HIMM_CONE_RAYS
#define HM_CFG_HIMM_CONE_RAYS 1
#endif
#ifndef HM_CFG_HIMM_CONE_HALF_DEG
#define HM_CFG_HIMM_CONE_HALF_DEG 15
#endif

// ---- VFH ---------------------------------------------------------------------------------------
/// Polar histogram sectors (VFH: 72 x 5 degrees), 8..120.
#ifndef HM_CFG_VFH_SECTORS
#define HM_CFG_VFH_SECTORS 72
#endif
/// VFH active region half-width in cells: the region is (2R+1)^2 cells centred on the robot
/// (VFH paper: w_s = 33, R = 16).
#ifndef HM_CFG_VFH_RADIUS_CELLS
#define HM_CFG_VFH_RADIUS_CELLS 16
#endif
/// Smoothing half-width l (VFH: 5), 0..15.
#ifndef HM_CFG_VFH_SMOOTH_L
#define HM_CFG_VFH_SMOOTH_L 5
#endif
/// Magnitude m = c^2 (a - b d) with d in cells: a and b (VFH: a - b d_max = 0).
#ifndef HM_CFG_VFH_A
#define HM_CFG_VFH_A 68
#endif
#ifndef HM_CFG_VFH_B
#define HM_CFG_VFH_B 3
#endif
/// Magnitude scale: m = (c^2 (a - b d)) >> shift.
#ifndef HM_CFG_VFH_MAG_SHIFT
#define HM_CFG_VFH_MAG_SHIFT 2
#endif
/// Default hysteresis thresholds (smoothed-density units, see kDefaultVfhParams).
#ifndef HM_CFG_VFH_TAU_LOW
#define HM_CFG_VFH_TAU_LOW 2000
#endif
#ifndef HM_CFG_VFH_TAU_HIGH
#define HM_CFG_VFH_TAU_HIGH 4000
#endif

namespace hm {

constexpr uint8_t kGridW = HM_CFG_GRID_W;              ///< window width, cells
constexpr uint8_t kGridH = HM_CFG_GRID_H;              ///< window height, cells
constexpr uint16_t kGridCellMm = HM_CFG_GRID_CELL_MM;  ///< cell edge, mm
constexpr uint8_t kGridCeiling = HM_CFG_GRID_CEILING;  ///< highest certainty count
constexpr uint8_t kGridInc = HM_CFG_GRID_INC;          ///< hit increment
constexpr uint8_t kGridDec = HM_CFG_GRID_DEC;          ///< pass-through decrement
constexpr uint8_t kGridClearStop =
    HM_CFG_GRID_CLEAR_STOP;  ///< count that ends a clearing ray (0 = off)
constexpr uint16_t kGridDecayTicks = HM_CFG_GRID_DECAY_TICKS;
constexpr uint8_t kGridGroShift = HM_CFG_GRID_GRO_SHIFT;

constexpr uint16_t kHimmMinRangeMm = HM_CFG_HIMM_MIN_RANGE_MM;
constexpr uint16_t kHimmMaxRangeMm = HM_CFG_HIMM_MAX_RANGE_MM;
constexpr uint16_t kHimmFreeRangeMm = HM_CFG_HIMM_FREE_RANGE_MM;
constexpr uint8_t kHimmConeRays = HM_CFG_HIMM_CONE_RAYS;
constexpr uint8_t kHimmConeHalfDeg = HM_CFG_HIMM_CONE_HALF_DEG;

constexpr uint8_t kVfhSectors = HM_CFG_VFH_SECTORS;
constexpr uint8_t kVfhRadiusCells = HM_CFG_VFH_RADIUS_CELLS;
constexpr uint8_t kVfhSmoothL = HM_CFG_VFH_SMOOTH_L;
constexpr uint8_t kVfhA = HM_CFG_VFH_A;
constexpr uint8_t kVfhB = HM_CFG_VFH_B;

/// Largest window edge any GridView may have (strips carry at most this many cells).
constexpr uint8_t kGridMaxEdge = 254;
/// Longest strip a GridView of this build can evict or restore, and so the largest edge it may
/// have: EvictedStrip's capacity, on the stack while scroll_to() hands a strip to its sink
/// ((n + 1) / 2 bytes). HM_CFG_GRID_STRIP_MAX_CELLS (4..254, even; default kGridMaxEdge) lets a
/// board whose every window is smaller keep that frame small (the Uno: its window's edge).
constexpr uint8_t kGridStripMaxCells = HM_CFG_GRID_STRIP_MAX_CELLS;
static_assert(kGridStripMaxCells >= 4 && kGridStripMaxCells <= kGridMaxEdge &&
                  kGridStripMaxCells >= kGridW && kGridStripMaxCells >= kGridH,
              "strip capacity: 4..254 and the configured window's edges");
/// Cells around the window covered by the 16-bit relative coordinates of the sonar update
/// (a ray from inside the window never ends farther out than this).
constexpr uint16_t kRayMarginCells =
    static_cast<uint16_t>(HM_CFG_HIMM_MAX_RANGE_MM / HM_CFG_GRID_CELL_MM + 2);
/// Largest window-relative coordinate (mm) the sonar update converts to cells.
constexpr uint32_t kRayRelMaxMm = (2u * kRayMarginCells + kGridMaxEdge) * HM_CFG_GRID_CELL_MM;
static_assert(kRayRelMaxMm < 65536u,
              "window-relative millimetres must fit 16 bits: lower the max range or the cell size");

static_assert(kGridCeiling >= 1 && kGridCeiling <= 14, "ceiling must fit a nibble next to code 0");
static_assert(kGridInc >= 1 && kGridInc <= kGridCeiling, "increment in 1..ceiling");
static_assert(kGridDec >= 1 && kGridDec <= kGridCeiling, "decrement in 1..ceiling");
static_assert(kGridClearStop <= kGridCeiling, "clearing stop: 0 (off) or a count in 1..ceiling");
static_assert(kGridGroShift <= 7, "GRO shift 0..7");
static_assert(kGridW % 2 == 0 && kGridW >= 4 && kGridW <= kGridMaxEdge, "grid width: even, 4..254");
static_assert(kGridH % 2 == 0 && kGridH >= 4 && kGridH <= kGridMaxEdge,
              "grid height: even, 4..254");
static_assert(kGridCellMm >= 10 && kGridCellMm <= 1000, "cell size 10..1000 mm");
static_assert(kHimmMinRangeMm < kHimmMaxRangeMm, "min range below max range");
static_assert(kHimmFreeRangeMm <= kHimmMaxRangeMm, "free-range limit within max range");
static_assert(kHimmMaxRangeMm / kGridCellMm <= 250, "a ray must stay below 251 cells");
static_assert(kHimmConeRays >= 1 && kHimmConeRays <= 9, "1..9 rays per cone");
static_assert(kVfhSectors >= 8 && kVfhSectors <= 120, "8..120 VFH sectors");
static_assert(kVfhRadiusCells >= 2 && 2 * kVfhRadiusCells + 1 <= kGridW &&
                  2 * kVfhRadiusCells + 1 <= kGridH,
              "VFH region must fit in the window");
static_assert(kVfhSmoothL <= 15 && 2 * kVfhSmoothL + 1 <= kVfhSectors, "smoothing width");

}  // namespace hm
