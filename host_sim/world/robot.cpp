// Differential-drive physics (see robot.hpp; rationale at the end).
#include "hm/sim/robot.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "hm/sim/sim_error.hpp"

namespace hm {
namespace sim {
namespace {

using geo::kPi;

int64_t floor_i64(double v) {
  return static_cast<int64_t>(std::floor(v));
}

}  // namespace

RobotSim::RobotSim(const DriveConfig& config, const World& world, const Pose2& start, Rng rng)
    : config_(config), world_(world), rng_(rng), pose_(start) {
  counts_per_wheel_rev_ =
      config_.counts_per_rev * (config_.encoder_on_motor_shaft ? config_.gear_ratio : 1.0);
  max_wheel_rad_s_ = config_.max_motor_rpm * 2.0 * kPi / 60.0 / config_.gear_ratio;
  if (!world_.disc_free(start.x_m, start.y_m, config_.robot_radius_m)) {
    std::ostringstream s;
    s.precision(3);
    s << std::fixed << "robot start pose (" << start.x_m << ", " << start.y_m
      << ") overlaps a wall (robot radius " << config_.robot_radius_m << " m)";
    throw SimError(world_.source_path().empty() ? "<world>" : world_.source_path(), s.str());
  }
}

void RobotSim::set_duty(double left, double right) {
  duty_[0] = std::clamp(left, -1.0, 1.0);
  duty_[1] = std::clamp(right, -1.0, 1.0);
}

uint8_t RobotSim::encoder_level(int wheel, int channel) const {
  const int64_t c = state_[wheel];
  const int64_t phase = ((c % 4) + 4) % 4;  // Gray sequence 00, 10, 11, 01 (A leads forward)
  if (config_.encoder == EncoderType::SingleChannel)
    return channel == 0 ? static_cast<uint8_t>(((c % 2) + 2) % 2) : 0;
  if (channel == 0) return (phase == 1 || phase == 2) ? 1 : 0;
  return (phase == 2 || phase == 3) ? 1 : 0;
}

void RobotSim::advance_encoder(int wheel, double d_counts, uint64_t t0_us, uint64_t dt_us) {
  const double p0 = position_counts_[wheel];
  const double p1 = p0 + d_counts;
  position_counts_[wheel] = p1;
  const int64_t s1 = floor_i64(p1);
  while (state_[wheel] != s1) {
    const bool fwd = s1 > state_[wheel];
    const int64_t boundary = fwd ? state_[wheel] + 1 : state_[wheel];  // position crossed
    const int64_t before = state_[wheel];
    state_[wheel] += fwd ? 1 : -1;
    const double frac = d_counts != 0.0 ? (static_cast<double>(boundary) - p0) / d_counts : 0.0;
    EncoderEdge e;
    e.t_us = t0_us + static_cast<uint64_t>(
                         std::llround(std::clamp(frac, 0.0, 1.0) * static_cast<double>(dt_us)));
    e.wheel = static_cast<uint8_t>(wheel);
    if (config_.encoder == EncoderType::SingleChannel) {
      ++count_[wheel];
      e.channel = 0;
      e.level = encoder_level(wheel, 0);
    } else {
      count_[wheel] = state_[wheel];
      // Between phases 0-1 and 2-3 channel A changes, between 1-2 and 3-0 channel B.
      const int64_t low = fwd ? before : state_[wheel];
      const int64_t phase = ((low % 4) + 4) % 4;
      e.channel = (phase == 0 || phase == 2) ? 0 : 1;
      e.level = encoder_level(wheel, e.channel);
    }
    edges_.push_back(e);
  }
}

std::vector<EncoderEdge> RobotSim::take_edges() {
  std::stable_sort(edges_.begin(), edges_.end(), [](const EncoderEdge& a, const EncoderEdge& b) {
    return a.t_us != b.t_us ? a.t_us < b.t_us : a.wheel < b.wheel;
  });
  std::vector<EncoderEdge> out;
  out.swap(edges_);
  return out;
}

void RobotSim::step(uint64_t dt_us) {
  const double dt = static_cast<double>(dt_us) * 1e-6;
  // Motor lag: exact solution of tau * dw/dt = target - w over the step.
  double dphi[2];
  const double decay = config_.motor_tau_s > 0.0 ? std::exp(-dt / config_.motor_tau_s) : 0.0;
  for (int w = 0; w < 2; ++w) {
    const double target = duty_[w] * max_wheel_rad_s_;
    const double w0 = wheel_rad_s_[w];
    dphi[w] = target * dt + (w0 - target) * config_.motor_tau_s * (1.0 - decay);
    wheel_rad_s_[w] = target + (w0 - target) * decay;
  }
  // Ground travel with true diameters and slip noise (two draws every step, see notes).
  const double r_l = 0.5 * config_.wheel_diameter_m * (1.0 + config_.left_diameter_error);
  const double r_r = 0.5 * config_.wheel_diameter_m * (1.0 + config_.right_diameter_error);
  const double z_l = rng_.normal();
  const double z_r = rng_.normal();
  double s_l = dphi[0] * r_l;
  double s_r = dphi[1] * r_r;
  s_l += config_.slip_sigma_sqrt_m * std::sqrt(std::fabs(s_l)) * z_l;
  s_r += config_.slip_sigma_sqrt_m * std::sqrt(std::fabs(s_r)) * z_r;
  const double base = config_.base_width_m * (1.0 + config_.base_width_error);
  const double ds = 0.5 * (s_l + s_r);
  const double dth = (s_r - s_l) / base;

  // Move in pieces short enough not to jump over a wall; stop at the contact point.
  const double piece_m = 0.25 * std::min(config_.robot_radius_m, world_.resolution_m());
  const int pieces = std::max(1, static_cast<int>(std::ceil(std::fabs(ds) / piece_m)));
  double done_m = 0.0;
  bool blocked = false;
  for (int k = 0; k < pieces && !blocked; ++k) {
    const double step_ds = ds / pieces;
    const double step_th = dth / pieces;
    const double mid = pose_.theta_rad + 0.5 * step_th;
    const double sinc = std::fabs(step_th) < 1e-9 ? 1.0 : std::sin(0.5 * step_th) / (0.5 * step_th);
    const double nx = pose_.x_m + step_ds * sinc * std::cos(mid);
    const double ny = pose_.y_m + step_ds * sinc * std::sin(mid);
    if (world_.disc_free(nx, ny, config_.robot_radius_m)) {
      pose_.x_m = nx;
      pose_.y_m = ny;
      pose_.theta_rad += step_th;
      done_m += step_ds;
      continue;
    }
    blocked = true;
    double lo = 0.0, hi = 1.0;  // bisection on the free fraction of this piece
    for (int it = 0; it < 20; ++it) {
      const double f = 0.5 * (lo + hi);
      if (world_.disc_free(pose_.x_m + f * (nx - pose_.x_m), pose_.y_m + f * (ny - pose_.y_m),
                           config_.robot_radius_m))
        lo = f;
      else
        hi = f;
    }
    pose_.x_m += lo * (nx - pose_.x_m);
    pose_.y_m += lo * (ny - pose_.y_m);
    done_m += lo * step_ds;
    pose_.theta_rad += dth - k * step_th;  // the rest of the turn still happens (disc is round)
  }
  pose_.theta_rad = geo::wrap_rad(pose_.theta_rad);

  // Encoders see wheel rotation; when blocked the translational part stalls.
  const double frac = (blocked && ds != 0.0) ? done_m / ds : 1.0;
  const double trans = 0.5 * (dphi[0] + dphi[1]) * frac;
  const double rot = 0.5 * (dphi[1] - dphi[0]);
  const double to_counts = counts_per_wheel_rev_ / (2.0 * kPi);
  advance_encoder(0, (trans - rot) * to_counts, now_us_, dt_us);
  advance_encoder(1, (trans + rot) * to_counts, now_us_, dt_us);
  if (blocked) {
    const double spin = 0.5 * (wheel_rad_s_[1] - wheel_rad_s_[0]);
    wheel_rad_s_[0] = -spin;
    wheel_rad_s_[1] = spin;
  }

  // A contact starts when a step is blocked; it ends once the robot is half a cell clear.
  if (blocked && !touching_) ++collisions_;
  if (blocked) {
    touching_ = true;
  } else if (touching_ && world_.disc_free(pose_.x_m, pose_.y_m,
                                           config_.robot_radius_m + 0.5 * world_.resolution_m())) {
    touching_ = false;
  }

  const double v_new = dt > 0.0 ? done_m / dt : 0.0;
  a_forward_m_s2_ = dt > 0.0 ? (v_new - v_m_s_) / dt : 0.0;
  v_m_s_ = v_new;
  omega_rad_s_ = dt > 0.0 ? dth / dt : 0.0;
  distance_m_ += std::fabs(done_m);
  now_us_ += dt_us;
}

void Servo::set_target_rad(double target_rad) {
  target_rad_ =
      std::clamp(target_rad, config_.min_deg * kPi / 180.0, config_.max_deg * kPi / 180.0);
}

void Servo::step(uint64_t dt_us) {
  const double max_move = config_.slew_deg_s * kPi / 180.0 * static_cast<double>(dt_us) * 1e-6;
  angle_rad_ += std::clamp(target_rad_ - angle_rad_, -max_move, max_move);
}

}  // namespace sim
}  // namespace hm

// Notes
// - Slip: each wheel's ground travel s becomes s + k * sqrt(|s|) * N(0, 1) with
//   k = slip_sigma_sqrt_m, so the variance grows with the distance rolled (k^2 per metre) and
//   does not depend on the step size. Two normals are drawn every step, moving or not, so the
//   random stream stays aligned when the command sequence changes.
// - Systematic error (Borenstein's UMBmark types A and B): the firmware assumes the nominal
//   diameter and base width; the truth uses nominal * (1 + error).
// - Collisions: the body is a disc. A step is cut into pieces of at most a quarter of
//   min(radius, cell size), so a piece cannot cross a wall; a blocked piece is bisected to the
//   last free fraction (the contact point, within 2^-20 of the piece). Rotation is always allowed
//   (a disc turning in place sweeps no new area). A contact is counted when a step is blocked and
//   the robot has not been half a cell clear of walls since the previous blocked step.
// - Encoder positions advance linearly within a step, which sets the interpolated edge times.
