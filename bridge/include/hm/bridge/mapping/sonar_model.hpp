/// @file
/// Sonar beam model for the Bayesian log-odds layer (derivation and sources at the end of
/// sonar_model.cpp). A reading of range R splits its cone into Region II (cells wholly before the
/// echoing surface: no echo came from there, free evidence), the arc (cells whose near face lies
/// within a few sigma of R: the echo came from one of them) and Region III (beyond: nothing).
/// Both kinds of evidence scale with the probability d(r, alpha) that an occupied cell at range r
/// and angle alpha from the axis returns the echo; the lecture's weight (Murphy, ch. 11) gives its
/// fall-off, the wall direction around a cell (MURIEL) its dependence on incidence.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hm/bridge/mapping/cell.hpp"

namespace hm::mapping {

/// Parameters of the sonar model (distances in metres, angles in radians, probabilities in (0, 1)).
struct SonarModelParams {
  double max_range_m = 4.0;   ///< R in the weight formula; echoes beyond it count as no-echo
  double min_range_m = 0.02;  ///< readings shorter than this are ignored (HC-SR04 minimum)
  /// Standard deviation of where a reading puts the echoing surface, in metres:
  /// max(range_sigma_min_m, range_sigma_frac * range). The floor covers the fused pose's position
  /// error (a few cm), the fraction the sonar's random error per ping (the HC-SR04 of the thesis:
  /// 3 %). handymap-sim takes its robot's sonar.noise_frac, handymap-bridge --sonar-noise.
  double range_sigma_min_m = 0.02;
  double range_sigma_frac = 0.03;
  double free_prob_min = 0.30;  ///< P(occupied) after one reading of Region II on the axis at
                                ///< r = 0 (< 0.5); fixes the peak detection probability
  /// Region II covers only |angle from axis| <= free_cone_fraction * half-angle (0, 1]: the cone's
  /// edges meet walls at the most grazing angles and lose their echoes first.
  double free_cone_fraction = 0.5;
  /// A free-evidence ray stops at the first cell whose P(occupied) is at least this: the cells
  /// behind a known obstacle get nothing from a reading that passed it.
  double free_stop_prob = 0.65;
  /// Beyond this angle between the beam and a smooth wall's normal, the wall returns no echo
  /// (specular reflection; HC-SR04 on painted walls, see the notes). A free ray stops at a cell
  /// with occupied evidence on a known wall met beyond it.
  double critical_incidence_rad = 0.5235987755982988;
  /// Occupied cells around a cell count as a wall (a line with a direction) when the anisotropy
  /// (l1 - l2) / (l1 + l2) of their scatter is at least this, in [0, 1].
  double wall_anisotropy_min = 0.5;
  /// Probability that an echo comes from none of the arc's cells (crosstalk, multipath, noise).
  double false_echo_prob = 0.05;
  /// A no-echo reading clears a band of half a cell around the beam axis up to this range, with
  /// no_echo_weight times the free evidence of an echo, and stops at any occupied evidence.
  double free_limit_m = 1.5;
  double no_echo_weight = 0.5;
};

/// One sonar measurement in world coordinates.
struct SonarReading {
  double x_m = 0.0;  ///< sensor position (m)
  double y_m = 0.0;
  double theta_rad = 0.0;       ///< beam axis heading (rad, CCW from +x)
  double range_m = 0.0;         ///< measured range (m); ignored when echo is false
  double half_angle_rad = 0.2;  ///< cone half-angle beta (rad, > 0)
  bool echo = true;             ///< false: no echo (timeout / max range), never marks obstacles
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

/// The lecture's beam weight w in [0, 1] at cell_range_m >= 0 from the sensor and off_axis_rad in
/// [0, half_angle_rad] from the axis (1 at the sensor on the axis); 0 outside the cone.
double sonar_beam_weight(const SonarModelParams& p, double half_angle_rad, double cell_range_m,
                         double off_axis_rad);

/// Probability in [0, 1) that an occupied cell of unknown surface direction, at cell_range_m >= 0
/// from the sensor and off_axis_rad in [0, half_angle_rad] from the beam axis, returns the echo;
/// 0 outside the cone.
double sonar_detection_prob(const SonarModelParams& p, double half_angle_rad, double cell_range_m,
                            double off_axis_rad);

/// Log-odds increment (<= 0) of a Region II cell: log(1 - d) with d = sonar_detection_prob.
double sonar_free_delta(const SonarModelParams& p, double half_angle_rad, double cell_range_m,
                        double off_axis_rad);

/// Log-odds increment (>= 0) of one arc cell of an echo: the echo came from this cell or another
/// arc cell (explaining away). detect in [0, 1) is the probability that the cell, if occupied,
/// returns this echo; others_silent in (0, 1] the probability that no other arc cell does (the
/// product of 1 - P(occ) * detect over them), false_echo_prob the chance the echo came from none.
double arc_occupied_delta(double detect, double others_silent, double false_echo_prob);

/// log(p / (1 - p)) for p in (0, 1).
double logit(double p);

/// Per-half-angle table of the model over (range, tangent of the off-axis angle), so a reading's
/// cells need no trigonometry or logarithm: free increment and detection probability.
class SonarTable {
 public:
  /// Builds the table for params p and cone half-angle half_angle_rad (> 0), with range steps of
  /// range_step_m (> 0) up to p.max_range_m plus one step.
  SonarTable(const SonarModelParams& p, double half_angle_rad, double range_step_m);
  /// Half-angle the table was built for (rad).
  double half_angle_rad() const { return half_angle_rad_; }
  /// Free increment at range r_m (>= 0, m) and |tan(off-axis)| tan_off in [0, tan(half-angle)].
  float free_delta(double r_m, double tan_off) const { return free_[index(r_m, tan_off)]; }
  /// Detection probability at the same arguments.
  float detect(double r_m, double tan_off) const { return detect_[index(r_m, tan_off)]; }
  /// The lecture's beam weight w in [0, 1] at the same arguments: the detection probability of
  /// a wall known to face the beam.
  float strength(double r_m, double tan_off) const { return strength_[index(r_m, tan_off)]; }
  /// Standard normal cumulative distribution at x (tabulated over [-4, 4], 0 or 1 outside).
  double normal_cdf(double x) const;
  /// exp(-x^2 / 2), the normal density relative to its peak (tabulated over [-4, 4], 0 outside).
  double normal_peak(double x) const;

 private:
  size_t index(double r_m, double tan_off) const;

  double half_angle_rad_;
  double inv_range_step_;
  double inv_tan_step_;
  int32_t range_bins_;
  int32_t tan_bins_;
  std::vector<float> free_;
  std::vector<float> detect_;
  std::vector<float> strength_;
  std::vector<float> cdf_;
  std::vector<float> peak_;
};

}  // namespace hm::mapping
