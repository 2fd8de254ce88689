/// @file
/// Sonar beam model for the Bayesian log-odds layer: the mapping lecture's regions over the cone.
/// Region I (|r - range| <= tolerance): occupied evidence; Region II (r < range - tolerance): free
/// evidence; Region III (beyond): no update. Evidence strength falls off with the angle from the
/// beam axis and with the distance from the sensor (derivation at the end of sonar_model.cpp).
#pragma once
#include <optional>

#include "hm/bridge/mapping/cell.hpp"

namespace hm::mapping {

/// Parameters of the sonar model (all distances in metres, probabilities in (0, 1)).
struct SonarModelParams {
  double max_range_m = 4.0;      ///< R in the weight formula; echoes beyond it count as no-echo
  double min_range_m = 0.02;     ///< readings shorter than this are ignored (HC-SR04 minimum)
  double free_limit_m = 1.5;     ///< a no-echo reading clears Region II only up to this range
  double tolerance_m = 0.03;     ///< half-width of Region I around the measured range (HC-SR04:
                                 ///< about 3 % of range; integrate_sonar widens it to 0.75 cell)
  double occupied_prob_max = 0.75;  ///< P(occupied) on the axis at r = 0 in Region I (> 0.5)
  double free_prob_min = 0.30;      ///< P(occupied) on the axis at r = 0 in Region II (< 0.5)
  /// Region II covers only |angle from axis| <= free_cone_fraction * half-angle (0, 1]: a wall
  /// met at grazing incidence near the cone's edge returns no echo, so the cone's edges must not
  /// clear it (occupied evidence, Region I, still spans the whole cone).
  double free_cone_fraction = 0.5;
};

/// One sonar measurement in world coordinates.
struct SonarReading {
  double x_m = 0.0;          ///< sensor position (m)
  double y_m = 0.0;
  double theta_rad = 0.0;    ///< beam axis heading (rad, CCW from +x)
  double range_m = 0.0;      ///< measured range (m); ignored when echo is false
  double half_angle_rad = 0.2;  ///< cone half-angle beta (rad, > 0)
  bool echo = true;          ///< false: no echo (timeout / max range), never marks obstacles
};

/// Where a sonar sits on the robot: position in the robot frame (x forward, y left, m), beam
/// heading relative to the robot's heading (rad), and cone half-angle (rad).
struct SonarMount {
  double x_m = 0.0;
  double y_m = 0.0;
  double theta_rad = 0.0;
  double half_angle_rad = 0.2;
};

/// World-frame reading for a sensor at mount on a robot at (fused) pose robot: range_m in metres,
/// echo false for a timeout (range_m is then ignored).
SonarReading make_reading(const Pose2& robot, const SonarMount& mount, double range_m, bool echo);

/// Log-odds increment for one cell of one reading, or nullopt when the reading says nothing about
/// it (outside the cone, beyond Region I, beyond the free limit for no-echo, or an ignored
/// reading). cell_range_m >= 0 is the cell's distance from the sensor, off_axis_rad >= 0 its angle
/// from the beam axis (cells with off_axis_rad > half_angle_rad get nullopt), tolerance_m the
/// Region I half-width actually used (callers widen it to the cell size).
std::optional<double> sonar_logodds_delta(const SonarModelParams& p, const SonarReading& reading,
                                          double cell_range_m, double off_axis_rad,
                                          double tolerance_m);

/// log(p / (1 - p)) for p in (0, 1).
double logit(double p);

}  // namespace hm::mapping
