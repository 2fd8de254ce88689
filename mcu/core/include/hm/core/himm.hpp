/// @file
/// HIMM cell codes: how a bounded certainty count and "never observed" share one nibble.
///
/// Code 0 means never observed; code c + 1 holds certainty count c (0..kGridCeiling), so a
/// decremented ("observed free") cell is code 1 and never looks like an unobserved one. All
/// updates saturate at both ends. Rationale at the end of the file.
#pragma once
#include <stdint.h>

#include "hm/core/grid_config.hpp"

namespace hm {

constexpr uint8_t kCodeUnknown = 0;                                   ///< never observed
constexpr uint8_t kCodeFree = 1;                                      ///< observed, count 0
constexpr uint8_t kCodeMax = static_cast<uint8_t>(kGridCeiling + 1);  ///< count at the ceiling

/// Nibble code of certainty count @p count_cv (0..kGridCeiling; larger values saturate).
constexpr uint8_t code_from_count(uint8_t count_cv) {
  return static_cast<uint8_t>((count_cv > kGridCeiling ? kGridCeiling : count_cv) + 1);
}
/// Certainty count of a code (0 for never observed and for observed free).
constexpr uint8_t count_from_code(uint8_t code) {
  return static_cast<uint8_t>(code == kCodeUnknown ? 0 : code - 1);
}
/// True when the code has ever been observed.
constexpr bool code_observed(uint8_t code) {
  return code != kCodeUnknown;
}

/// Code after a pass-through (decrement by @p dec, floor at observed-free). Code 0 becomes 1.
constexpr uint8_t himm_dec(uint8_t code, uint8_t dec = kGridDec) {
  return static_cast<uint8_t>(code < dec + 1 ? kCodeFree : code - dec);
}
/// Code after a hit (increment by @p inc from count 0 if never observed, ceiling kCodeMax).
constexpr uint8_t himm_inc(uint8_t code, uint8_t inc = kGridInc) {
  return static_cast<uint8_t>((code == kCodeUnknown ? kCodeFree : code) + inc > kCodeMax
                                  ? kCodeMax
                                  : (code == kCodeUnknown ? kCodeFree : code) + inc);
}
/// Code at and above which a cell ends a clearing ray (kGridClearStop's count); above kCodeMax
/// (no cell reaches it) when the stop is off.
constexpr uint8_t kCodeClearStop =
    static_cast<uint8_t>(kGridClearStop == 0 ? kCodeMax + 1 : code_from_count(kGridClearStop));
/// True when a pass-through ray goes no further than this cell (confidently occupied): an echo's
/// ray decrements it, a no-echo ray leaves it alone.
constexpr bool himm_stops_clear(uint8_t code) {
  return code >= kCodeClearStop;
}
/// Code after one decay step: a positive count drops by one; free and unknown stay.
constexpr uint8_t himm_decay(uint8_t code) {
  return static_cast<uint8_t>(code <= kCodeFree ? code : code - 1);
}
/// Growth-rate operator: hit-cell code @p code plus (sum of the 8 neighbour counts) >> shift,
/// saturated at the ceiling. @p neighbour_sum_cv is the sum of counts (0..8*14).
constexpr uint8_t himm_gro(uint8_t code, uint16_t neighbour_sum_cv, uint8_t shift = kGridGroShift) {
  return static_cast<uint8_t>(code + (neighbour_sum_cv >> shift) > kCodeMax
                                  ? kCodeMax
                                  : code + (neighbour_sum_cv >> shift));
}

}  // namespace hm

// Rationale.
// HIMM (Borenstein & Koren 1991) keeps a count CV in 0..15 per cell: +3 on the one cell on the
// acoustic axis at the measured range, -1 on the cells between sensor and hit. For frontier
// exploration the bridge must also tell "never looked at" from "looked at and empty"; with a
// reserved code that costs nothing extra (still 4 bits, 0.5 byte per cell) at the price of one
// count level, so the ceiling is 14 instead of 15 (the lab's 10 fits unchanged). A separate seen
// bit-plane would cost 1/8 byte per cell more and a second memory access in the ray loop.
// Decay moves evidence of occupancy toward "free", never toward "unknown": a decayed free cell
// is still one the robot has seen, which is what frontier search needs.
// Clearing stop (HM_CFG_GRID_CLEAR_STOP, default count 7). Published HIMM decrements every cell
// between the sensor and the echo, so a wall that a beam meets at a grazing angle, or misses
// (specular reflection, no echo), is erased by rays that cannot have passed it. Here a ray
// decrements the cells before the first one whose count is >= the stop and nothing behind it,
// not the echo's cell either (an echo from behind a known obstacle is not evidence for a cell it
// hides). The stop cell itself follows the bridge's log-odds layer (sonar_model.cpp):
// - a no-echo reading leaves it alone: a timeout is what every specular wall in the cone gives,
//   so it is no evidence against the wall;
// - an echo's ray takes its -1: an echo from farther away along the axis is weak evidence that
//   the cell is not there, and a wrong "occupied" (odometry drift, cross-talk) wears down instead
//   of blocking forever (decay is off). Leaving it alone for echoes too (tried) gave the same
//   walls-as-free and recall within 0.01 on replayed sensor logs, occupied precision 0.03-0.04
//   lower, and one quality-gate run (round_room, thesis robot, seed 1) ended its exploration at
//   22 s with coverage 0.87.
// Why 7: Borenstein & Koren give no such threshold (CVmax = 15 and I+ = 3 are "chosen
// arbitrarily" / by experiment), so it follows from the count rule. With +3 / -1 a cell needs
// three echoes (3, 6, 9) to pass 6, so one or two stray echoes in a cell (cross-talk, multipath)
// do not block, while a wall face seen three times blocks and keeps blocking through two echo
// rays that contradict it (9 - 2 = 7). It is also the middle of the 0..14 range and reachable
// under the Uno's ceiling of 10.
// GRO: Murphy (Intro to AI Robotics, 11.5) describes a 3x3 mask that adds the neighbours'
// certainty to a hit cell so clustered hits grow faster; the mask weight here is 1/2^shift for
// each neighbour (default 1/2) and 1 for the centre, applied after the +I increment.
