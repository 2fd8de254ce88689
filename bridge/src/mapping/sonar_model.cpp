/// @file
/// Sonar model: detection probability, free and arc increments, the per-half-angle table (see
/// sonar_model.hpp; derivation and sources at the end of this file).
#include "hm/bridge/mapping/sonar_model.hpp"

#include <algorithm>
#include <cmath>

namespace hm::mapping {

namespace {

constexpr double kCdfHalfRange = 4.0;  // the normal CDF table spans [-4, 4]
constexpr double kCdfStepsPerUnit = 32.0;

}  // namespace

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

double logit(double p) {
  return std::log(p / (1.0 - p));
}

double sonar_beam_weight(const SonarModelParams& p, double half_angle_rad, double cell_range_m,
                         double off_axis_rad) {
  const double beta = half_angle_rad;
  if (beta <= 0.0 || cell_range_m < 0.0 || off_axis_rad < 0.0 || off_axis_rad > beta) {
    return 0.0;
  }
  const double r_big = p.max_range_m;
  const double range_term = std::clamp((r_big - cell_range_m) / r_big, 0.0, 1.0);
  const double angle_term = (beta - off_axis_rad) / beta;
  return 0.5 * (range_term + angle_term);
}

double sonar_detection_prob(const SonarModelParams& p, double half_angle_rad, double cell_range_m,
                            double off_axis_rad) {
  const double w = sonar_beam_weight(p, half_angle_rad, cell_range_m, off_axis_rad);
  const double k = std::clamp(0.5 - p.free_prob_min, 0.0, 0.4999);
  return 2.0 * k * w / (0.5 + k * w);
}

double sonar_free_delta(const SonarModelParams& p, double half_angle_rad, double cell_range_m,
                        double off_axis_rad) {
  return std::log1p(-sonar_detection_prob(p, half_angle_rad, cell_range_m, off_axis_rad));
}

double arc_occupied_delta(double detect, double others_silent, double false_echo_prob) {
  const double q =
      std::clamp(others_silent, 0.0, 1.0) * (1.0 - std::clamp(false_echo_prob, 1e-6, 1.0));
  const double d = std::clamp(detect, 0.0, 1.0);
  return std::log((1.0 - (1.0 - d) * q) / (1.0 - q));
}

SonarTable::SonarTable(const SonarModelParams& p, double half_angle_rad, double range_step_m)
    : half_angle_rad_(half_angle_rad), inv_range_step_(1.0 / range_step_m) {
  constexpr int32_t kTanBins = 64;
  const double tan_beta = std::tan(half_angle_rad);
  tan_bins_ = kTanBins;
  inv_tan_step_ = double(kTanBins) / tan_beta;
  range_bins_ = static_cast<int32_t>(std::ceil(p.max_range_m * inv_range_step_)) + 2;
  free_.resize(size_t(range_bins_) * size_t(tan_bins_ + 1));
  detect_.resize(free_.size());
  strength_.resize(free_.size());
  const int32_t cdf_n = static_cast<int32_t>(2.0 * kCdfHalfRange * kCdfStepsPerUnit) + 1;
  cdf_.resize(size_t(cdf_n));
  peak_.resize(size_t(cdf_n));
  for (int32_t i = 0; i < cdf_n; ++i) {
    const double x = -kCdfHalfRange + i / kCdfStepsPerUnit;
    cdf_[size_t(i)] = static_cast<float>(0.5 * std::erfc(-x / std::sqrt(2.0)));
    peak_[size_t(i)] = static_cast<float>(std::exp(-0.5 * x * x));
  }
  cdf_.front() = 0.0f;
  cdf_.back() = 1.0f;
  peak_.front() = 0.0f;
  peak_.back() = 0.0f;
  for (int32_t i = 0; i < range_bins_; ++i) {
    for (int32_t j = 0; j <= tan_bins_; ++j) {
      // Bin centres; the last tangent bin is the cone's edge itself.
      const double r = (i + 0.5) * range_step_m;
      const double a = std::atan(std::min(tan_beta, (j + 0.5) / inv_tan_step_));
      const size_t k = size_t(i) * size_t(tan_bins_ + 1) + size_t(j);
      const double d = sonar_detection_prob(p, half_angle_rad, r, a);
      detect_[k] = static_cast<float>(d);
      strength_[k] = static_cast<float>(sonar_beam_weight(p, half_angle_rad, r, a));
      free_[k] = static_cast<float>(std::log1p(-d));
    }
  }
}

namespace {

// Linear interpolation in a table sampled at -kCdfHalfRange + i / kCdfStepsPerUnit; below and
// above the table, its first and last values.
double interpolate(const std::vector<float>& t, double x) {
  const double u = (x + kCdfHalfRange) * kCdfStepsPerUnit;
  if (u <= 0.0) {
    return double(t.front());
  }
  const size_t i = static_cast<size_t>(u);
  if (i + 1 >= t.size()) {
    return double(t.back());
  }
  const double f = u - double(i);
  return double(t[i]) + f * double(t[i + 1] - t[i]);
}

}  // namespace

double SonarTable::normal_cdf(double x) const {
  return interpolate(cdf_, x);
}

double SonarTable::normal_peak(double x) const {
  return interpolate(peak_, x);
}

size_t SonarTable::index(double r_m, double tan_off) const {
  const int32_t i = std::clamp(static_cast<int32_t>(r_m * inv_range_step_), 0, range_bins_ - 1);
  const int32_t j = std::clamp(static_cast<int32_t>(tan_off * inv_tan_step_), 0, tan_bins_);
  return size_t(i) * size_t(tan_bins_ + 1) + size_t(j);
}

}  // namespace hm::mapping

// Derivation and sources.
//
// Beam strength and detection. The lecture's (Murphy, "Introduction to AI Robotics", ch. 11)
// Bayesian sonar model weights a cell at range r and angle alpha from the axis of a cone of
// half-angle beta and maximum range R by w = ((R - r)/R + (beta - alpha)/beta) / 2 in [0, 1]. We
// read w as the beam's strength there. An occupied cell of unknown surface direction returns the
// echo with probability d = 2kw / (0.5 + kw), k = 0.5 - free_prob_min, chosen so that a Region II
// cell's increment log(1 - d) equals logit(0.5 - k w), the lecture's Region II update of the
// previous model (P = 0.30 on the axis at r = 0). Konolige's MURIEL ("Improved occupancy grids for
// map building", Autonomous Robots 4, 1997) makes the chance of a return depend on the angle
// between the beam and the surface: where the occupied cells around a cell form a wall (their
// scatter matrix is a line, anisotropy >= wall_anisotropy_min), the ray from the sensor meets it
// either within the critical incidence (d = w: a smooth wall facing the beam echoes) or beyond it
// (d = 0: the HC-SR04's ping glances off, a miss there is no evidence of free space).
//
// Range. An occupied cell echoes from its near face, half a cell (projected on the beam) before
// its centre; the measured range scatters around it with sigma = max(range_sigma_min_m,
// range_sigma_frac * range). The floor is the fused pose's position error (a few cm with encoders
// alone), the fraction the sensor's random error per ping, drawn afresh for every ping (the
// thesis measured 3 % for the HC-SR04; host_sim draws the robot's sonar.noise_frac, and its
// in-process bridge is given the same figure). A model narrower than the sensor's scatter reads a
// ping that came back one sigma long as strong free evidence on the wall that returned it: with
// the thesis robot a 1 % model left 26 % of the wall cells free against 22 % at 3 % (tools/quality,
// 17 worlds, seeds 1-3; sonar noise alone: 9.0 % against 6.8 %). For a cell at distance z before
// the measured range, on_arc = exp(-u^2 / 2) with u = (z + h) / sigma is how well the cell explains
// the range, and before = Phi((z - h) / sigma) (1 - on_arc) the probability that it lies wholly in
// front of the echoing surface, less the part of it that explains the echo.
//
// Region II (free). P(no echo from c before R | c occupied) = 1 - d before, P(... | c free) = 1,
// so the increment is log(1 - d before). Free evidence covers the inner part of the cone only
// (the edges meet walls at the most grazing angles) and stops, per angular bin, at the first cell
// with P >= free_stop_prob or with occupied evidence on a grazed wall. The cells behind get
// nothing. The blocking cell itself gets nothing when grazed; met nearer to the normal it still
// takes the reading's own evidence, so that a phantom (a spurious arc cell that reached the
// threshold) can be contradicted by the readings that pass through it. Holding every blocking cell
// fixed instead left phantom bands one to three cells thick in front of walls (host_sim replays,
// thesis_room: accuracy 0.85 against 0.95).
//
// Arc (occupied). The echo came from at least one arc cell, or is false (probability eps). With
// the cells independent, q_j = P(occ_j) d_j on_arc_j, and S_i = prod_{j != i}(1 - q_j) the
// probability that no other visible arc cell returns it:
//   P(echo | occ_i) = 1 - (1 - eps)(1 - d_i on_arc_i) S_i,   P(echo | free_i) = 1 - (1 - eps) S_i,
// and the log-odds increment of cell i is the log of their ratio. A known wall facing the beam
// takes the evidence and leaves little to the cells beside it (confidently free ones included); a
// lone unknown cell among free ones takes it all; on an unknown map a single pose's arc gets
// little, as its readings cannot say where on the arc the echo came from (MURIEL's point that
// repeated readings from one pose are not independent). Arc cells hidden behind a blocking cell of
// their bin cannot have returned the echo and are skipped. This is the forward (measurement)
// model of Thrun's "Learning occupancy grid maps with forward sensor models" (Autonomous Robots
// 15, 2003) applied reading by reading against the current map, instead of the inverse model's
// independent update of every arc cell, which painted arcs as wide as the cone. Confidently free
// cells still take a little: giving them nothing left walls that a specular reading had cleared
// before anything saw them permanently free (walls_as_free 0.13 against 0.03 on thesis_room).
//
// No echo. A timeout says nothing of where an obstacle is and is produced by every specular wall
// in the cone, so it clears only a half-cell band on the axis, up to free_limit_m, at half the free
// evidence, and stops at any cell with occupied evidence, which it leaves alone. ROS's
// range_sensor_layer does not clear on a max-range reading by default (clear_on_max_reading:
// false); Cartographer inserts a missing return as a weak miss (miss probability 0.49 against hits
// of 0.55). We keep a little clearing so that open space beyond the sonar's reach can be explored.
