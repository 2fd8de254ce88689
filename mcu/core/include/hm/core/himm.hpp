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

constexpr uint8_t kCodeUnknown = 0;                          ///< never observed
constexpr uint8_t kCodeFree = 1;                             ///< observed, count 0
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
constexpr bool code_observed(uint8_t code) { return code != kCodeUnknown; }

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
// GRO: Murphy (Intro to AI Robotics, 11.5) describes a 3x3 mask that adds the neighbours'
// certainty to a hit cell so clustered hits grow faster; the mask weight here is 1/2^shift for
// each neighbour (default 1/2) and 1 for the centre, applied after the +I increment.
