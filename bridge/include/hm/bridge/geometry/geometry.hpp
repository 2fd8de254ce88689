/// @file
/// The one geometry vocabulary of the bridge and the host simulator: angle constants, wrapping,
/// binary-angle (bam, 65536 = one turn) and unit conversions, planar points and poses, and pose
/// composition. Frames: x forward / east, y left / north, angles counter-clockwise from +x.
#pragma once
#include <cmath>
#include <cstdint>

namespace hm::geo {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;
inline constexpr double kRadPerBam = 2.0 * kPi / 65536.0;  ///< one binary-angle unit, rad

/// Wraps an angle (rad, any finite value) into [-pi, pi). Returns NaN for a non-finite input.
inline double wrap_rad(double a_rad) {
  double r = a_rad + kPi;
  // fmod is exact and returns r itself for |r| < 2 pi: the common case skips the library call
  // with the same result to the bit.
  if (!(std::fabs(r) < kTwoPi)) r = std::fmod(r, kTwoPi);
  if (r < 0.0) r += kTwoPi;
  return r - kPi;
}

/// Binary angle (0..65535, 65536 = one turn) to radians in [-pi, pi).
inline double rad_of_bam(uint16_t bam) {
  return wrap_rad(static_cast<double>(bam) * kRadPerBam);
}

/// Radians (any finite value) to the nearest binary angle, modulo one turn.
uint16_t bam_of_rad(double rad);

/// Metres to the nearest millimetre (half away from zero).
inline int32_t mm_of_m(double m) {
  return static_cast<int32_t>(std::lround(m * 1000.0));
}

/// A planar point, m.
struct Point2 {
  double x_m = 0.0;
  double y_m = 0.0;
};

/// A planar pose: position (m) and heading (rad, CCW from +x).
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double theta_rad = 0.0;
};

/// Pose from the firmware's millimetre position and binary-angle heading.
inline Pose2 pose_of_mm_bam(int32_t x_mm, int32_t y_mm, uint16_t heading_bam) {
  return Pose2{x_mm / 1000.0, y_mm / 1000.0, rad_of_bam(heading_bam)};
}

/// a * r: pose r (expressed in a's frame) in a's parent frame; heading wrapped to [-pi, pi).
Pose2 compose(const Pose2& a, const Pose2& r);

/// a^-1 * b: pose b expressed in a's frame; heading wrapped to [-pi, pi).
Pose2 relative(const Pose2& a, const Pose2& b);

/// Euclidean distance between the positions, m.
inline double distance_m(const Point2& a, const Point2& b) {
  return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m);
}
inline double distance_m(const Pose2& a, const Pose2& b) {
  return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m);
}
inline double distance_m(const Pose2& a, const Point2& b) {
  return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m);
}

}  // namespace hm::geo
