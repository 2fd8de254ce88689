/// @file
/// Sonar model regions and weights (see sonar_model.hpp; derivation at the end of this file).
#include "hm/bridge/mapping/sonar_model.hpp"

#include <algorithm>
#include <cmath>

namespace hm::mapping {

SonarReading make_reading(const Pose2& robot, const SonarMount& mount, double range_m, bool echo) {
  const double c = std::cos(robot.theta_rad);
  const double s = std::sin(robot.theta_rad);
  SonarReading r;
  r.x_m = robot.x_m + c * mount.x_m - s * mount.y_m;
  r.y_m = robot.y_m + s * mount.x_m + c * mount.y_m;
  r.theta_rad = robot.theta_rad + mount.theta_rad;
  r.range_m = range_m;
  r.half_angle_rad = mount.half_angle_rad;
  r.echo = echo;
  return r;
}

double logit(double p) { return std::log(p / (1.0 - p)); }

std::optional<double> sonar_logodds_delta(const SonarModelParams& p, const SonarReading& reading,
                                          double cell_range_m, double off_axis_rad,
                                          double tolerance_m) {
  const double beta = reading.half_angle_rad;
  if (beta <= 0.0 || off_axis_rad > beta || cell_range_m < 0.0) {
    return std::nullopt;
  }
  bool echo = reading.echo;
  if (echo && reading.range_m < p.min_range_m) {
    return std::nullopt;
  }
  if (echo && reading.range_m > p.max_range_m) {
    echo = false;
  }
  const double r_big = p.max_range_m;
  const double range_term = std::clamp((r_big - cell_range_m) / r_big, 0.0, 1.0);
  const double angle_term = (beta - off_axis_rad) / beta;
  const double weight = 0.5 * (range_term + angle_term);
  const double free_delta = logit(0.5 - (0.5 - p.free_prob_min) * weight);
  const bool in_free_cone = off_axis_rad <= p.free_cone_fraction * beta;
  if (!echo) {
    if (!in_free_cone) {
      return std::nullopt;
    }
    const double limit_m = std::min(p.free_limit_m, p.max_range_m);
    if (cell_range_m < limit_m) {
      return free_delta;
    }
    return std::nullopt;
  }
  if (cell_range_m < reading.range_m - tolerance_m) {
    if (!in_free_cone) {
      return std::nullopt;
    }
    return free_delta;
  }
  if (cell_range_m <= reading.range_m + tolerance_m) {
    return logit(0.5 + (p.occupied_prob_max - 0.5) * weight);
  }
  return std::nullopt;
}

}  // namespace hm::mapping

// Derivation. The lecture's (Murphy, "Introduction to AI Robotics", ch. 11) Bayesian sonar model
// uses, for a cell at distance r and angle alpha from the axis of a cone of half-angle beta and
// maximum range R, the weight w = ((R - r)/R + (beta - alpha)/beta) / 2 in [0, 1]:
//   Region I:  P(occ) = w * Max_occupied,  Region II: P(empty) = w.
// Taken literally, Region I at long range gives P(occ) < 0.5 (free evidence from an echo) and
// Region II near the cone edge gives P(occ) > 0.5; both are artefacts. We keep the weight and its
// fall-off with angle and range, but map it onto a probability that never crosses 0.5:
//   Region I:  p = 0.5 + (occupied_prob_max - 0.5) * w     (>= 0.5, occupied evidence)
//   Region II: p = 0.5 - (0.5 - free_prob_min) * w         (<= 0.5, free evidence)
// and add logit(p) to the cell's log-odds (the prior is 0.5, log-odds 0). A no-echo reading has no
// Region I at all (a timeout says nothing about where an obstacle is) and only clears Region II up
// to free_limit_m, because specular surfaces can swallow the echo of a closer obstacle.
