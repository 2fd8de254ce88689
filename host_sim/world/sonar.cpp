// HC-SR04 model (see sonar.hpp; rationale at the end).
#include "hm/sim/sonar.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace hm {
namespace sim {
namespace {

using geo::kDegToRad;
using geo::kPi;

}  // namespace

double speed_of_sound_m_s(double temperature_c) {
  return 331.3 * std::sqrt(1.0 + temperature_c / 273.15);
}

SonarModel::SonarModel(const SonarConfig& config, Rng rng)
    : config_(config), rng_(rng), c_m_s_(speed_of_sound_m_s(config.temperature_c)) {}

uint32_t SonarModel::echo_us_for(double range_m) const {
  return static_cast<uint32_t>(std::lround(2.0 * range_m / c_m_s_ * 1e6));
}

bool SonarModel::geometric_echo(const World& world, const Pose2& sensor, double& range_m,
                                double& incidence_rad) const {
  const int n = std::max(1, config_.rays);
  const double half = 0.5 * config_.cone_full_deg * kDegToRad;
  const double critical = config_.critical_angle_deg * kDegToRad;
  // The echo is the nearest hit (the first ray of equal ones) whose incidence is within the
  // critical angle. The rays are traced without normals, then the normals are estimated nearest
  // first until one passes: the same answer as estimating all, for one or two normals a ping.
  struct Candidate {
    double range_m;
    double ang;
  };
  thread_local std::vector<Candidate> hits;  // per thread: no allocation after the first ping
  hits.clear();
  for (int k = 0; k < n; ++k) {
    const double off = n == 1 ? 0.0 : -half + 2.0 * half * k / (n - 1);
    const double ang = sensor.theta_rad + off;
    const RayHit h = world.raycast(sensor.x_m, sensor.y_m, ang, config_.max_range_m,
                                   config_.normal_window_cells, false);
    if (h.hit) hits.push_back(Candidate{h.range_m, ang});
  }
  std::stable_sort(hits.begin(), hits.end(),
                   [](const Candidate& a, const Candidate& b) { return a.range_m < b.range_m; });
  for (const Candidate& c : hits) {
    const RayHit h = world.raycast(sensor.x_m, sensor.y_m, c.ang, config_.max_range_m,
                                   config_.normal_window_cells);
    const double cs = -(std::cos(c.ang) * h.normal_x + std::sin(c.ang) * h.normal_y);
    const double inc = std::acos(std::clamp(cs, -1.0, 1.0));
    if (inc > critical) continue;
    range_m = h.range_m;
    incidence_rad = inc;
    return true;
  }
  return false;
}

SonarReading SonarModel::ping(const World& world, const Pose2& sensor) {
  SonarReading r;
  double range = 0.0, inc = 0.0;
  // One noise draw per ping, whatever the geometry, keeps the random stream aligned across runs.
  const double z = rng_.normal();
  if (!geometric_echo(world, sensor, range, inc)) {
    r.echo_us = config_.timeout_us;
    return r;
  }
  r.echo = true;
  r.true_range_m = range;
  r.incidence_rad = inc;
  const double measured = range * (1.0 + config_.noise_frac * z);
  r.range_m = std::clamp(measured, config_.min_range_m, config_.max_range_m);
  r.echo_us = echo_us_for(r.range_m);
  return r;
}

SonarBank::SonarBank(const SonarConfig& config, std::vector<SonarMount> mounts, Rng rng)
    : config_(config), mounts_(std::move(mounts)), last_(mounts_.size()) {
  for (size_t i = 0; i < mounts_.size(); ++i) models_.emplace_back(config_, rng.stream(i));
}

Pose2 SonarBank::sensor_pose(size_t i, const Pose2& robot, double servo_rad) const {
  const SonarMount& m = mounts_[i];
  const double c = std::cos(robot.theta_rad), s = std::sin(robot.theta_rad);
  Pose2 p;
  p.x_m = robot.x_m + c * m.x_m - s * m.y_m;
  p.y_m = robot.y_m + s * m.x_m + c * m.y_m;
  p.theta_rad = geo::wrap_rad(robot.theta_rad + m.yaw_rad + (m.on_servo ? servo_rad : 0.0));
  return p;
}

SonarReading SonarBank::fire(size_t i, uint64_t now_us, const World& world, const Pose2& robot,
                             double servo_rad) {
  SonarReading r = models_[i].ping(world, sensor_pose(i, robot, servo_rad));
  if (config_.crosstalk) {
    const uint32_t min_echo_us = models_[i].echo_us_for(config_.min_range_m);
    const double max_sep = config_.crosstalk_max_sep_deg * kDegToRad;
    for (size_t j = 0; j < mounts_.size(); ++j) {
      const Shot& s = last_[j];
      if (j == i || !s.fired || !s.echo || now_us < s.t_us) continue;
      if (now_us - s.t_us >= config_.crosstalk_window_us) continue;
      if (std::fabs(geo::wrap_rad(mounts_[j].yaw_rad - mounts_[i].yaw_rad)) > max_sep) continue;
      const uint64_t arrival_us = s.t_us + s.echo_us;
      if (arrival_us <= now_us + min_echo_us) continue;
      const uint64_t heard_us = arrival_us - now_us;
      const uint64_t own_us = r.echo ? r.echo_us : config_.timeout_us;
      if (heard_us < own_us) {
        r.echo = true;
        r.crosstalk = true;
        r.echo_us = static_cast<uint32_t>(heard_us);
        r.range_m =
            static_cast<double>(heard_us) * 1e-6 * speed_of_sound_m_s(config_.temperature_c) / 2.0;
        r.true_range_m = 0.0;
      }
    }
  }
  last_[i] = Shot{true, now_us, r.echo, r.echo_us};
  return r;
}

}  // namespace sim
}  // namespace hm

// Notes
// - Specular model: a smooth wall reflects the ping away unless the beam meets it nearly head on.
//   Each of the `rays` rays returns an echo only when its incidence (angle between the ray and the
//   wall normal) is below critical_angle_deg; the nearest echoing ray wins, as the first echo to
//   come back ends the HC-SR04's measurement. A wall seen at grazing angles therefore vanishes
//   unless some ray of the cone meets a surface (a corner, an edge, furniture) facing the sensor.
// - Noise: measured = true * (1 + noise_frac * N(0, 1)), the thesis's ~3 % proportional error.
// - Crosstalk uses the neighbour's recorded echo time as the arrival time at this sensor, i.e. the
//   neighbour's reflector is assumed to lie between both sensors' beams; only neighbours that fired
//   earlier are seen.
