/// @file
/// Which way did the robot turn? The board check drives one wheel at a time; whether the robot
/// then turned clockwise or counter-clockwise tells a motor wired backwards (the wheel really ran
/// backwards) from an encoder wired backwards (it ran forwards but counted backwards). The
/// encoders cannot say which, the sonars can: the ranges of the ring (or of the sweep) taken while
/// the robot stood still before and after the run are two outlines of the same room, and the
/// rotation that lays the first onto the second has the sign of the turn.
#pragma once
#include <optional>
#include <vector>

#include "hm/bridge/mapping/sonar_model.hpp"

namespace hm::check {

/// The still ranges of every mount: one median range per mount index, or none (no echo).
using RangeProfile = std::vector<std::optional<double>>;

/// The best rotation and how clearly it beats its mirror image.
struct RotationEstimate {
  bool known = false;    ///< the sign is clear (see estimate_rotation)
  double yaw_rad = 0.0;  ///< robot rotation from the first profile to the second, CCW positive
  double cost_m = 0.0;   ///< mean range misfit of that rotation (robust, capped per mount)
  double mirror_cost_m = 0.0;  ///< ... of the best rotation the other way
  double still_cost_m = 0.0;   ///< ... of no rotation at all
  int matched = 0;             ///< mounts whose ray met the first outline under the best rotation
};

/// Median of @p ranges_m (none for an empty set).
std::optional<double> median_range(std::vector<double> ranges_m);

/// The robot's rotation between two still profiles taken with @p mounts (robot frame, the same
/// order as the profiles), about the robot's centre or a pivot up to 0.1 m to either side (a
/// single driven wheel turns the robot about the other one). The first profile's echo points, in
/// bearing order, make a polygon; each mount's ray in the rotated frame is cut with it and
/// compared with the second profile. Clockwise and counter-clockwise rotations are searched
/// separately: over 0.6..1.5 x @p expected_abs_yaw_rad (the size of the turn the encoders
/// report) when that is at least 8 deg, else over 8..110 deg. known is set when the better
/// direction matched at least 3 mounts and its cost is below two thirds of the other direction's
/// and of no rotation's, and 2 cm lower than each.
RotationEstimate estimate_rotation(const std::vector<mapping::SonarMount>& mounts,
                                   const RangeProfile& before, const RangeProfile& after,
                                   double expected_abs_yaw_rad = 0.0);

}  // namespace hm::check
