/// @file
/// Pose algebra and angle conversions (geometry.hpp).
#include "hm/bridge/geometry/geometry.hpp"

namespace hm::geo {

uint16_t bam_of_rad(double rad) {
  double turns = rad / (2.0 * kPi);
  turns -= std::floor(turns);
  const long v = std::lround(turns * 65536.0);
  return static_cast<uint16_t>(static_cast<unsigned long>(v) & 0xFFFFu);
}

Pose2 compose(const Pose2& a, const Pose2& r) {
  const double c = std::cos(a.theta_rad);
  const double s = std::sin(a.theta_rad);
  return Pose2{a.x_m + c * r.x_m - s * r.y_m, a.y_m + s * r.x_m + c * r.y_m,
               wrap_rad(a.theta_rad + r.theta_rad)};
}

Pose2 relative(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.theta_rad);
  const double s = std::sin(a.theta_rad);
  const double dx = b.x_m - a.x_m;
  const double dy = b.y_m - a.y_m;
  return Pose2{c * dx + s * dy, -s * dx + c * dy, wrap_rad(b.theta_rad - a.theta_rad)};
}

}  // namespace hm::geo
