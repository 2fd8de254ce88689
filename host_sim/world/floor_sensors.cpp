// Light and ground sensor models (see floor_sensors.hpp).
#include "hm/sim/floor_sensors.hpp"

#include <algorithm>
#include <cmath>

namespace hm {
namespace sim {
namespace {

using geo::kPi;

Pose2 mounted(const Pose2& robot, const SensorMount& m) {
  const double c = std::cos(robot.theta_rad), s = std::sin(robot.theta_rad);
  return Pose2{robot.x_m + c * m.x_m - s * m.y_m, robot.y_m + s * m.x_m + c * m.y_m,
               robot.theta_rad + m.yaw_rad};
}

uint16_t to_adc(double v, uint16_t adc_max) {
  return static_cast<uint16_t>(std::lround(std::clamp(v, 0.0, 1.0) * adc_max));
}

}  // namespace

LightSensor::LightSensor(const LightSensorConfig& config, const SensorMount& mount, Rng rng)
    : config_(config), mount_(mount), rng_(rng) {}

double LightSensor::lux(const World& world, const Pose2& robot) const {
  const Pose2 p = mounted(robot, mount_);
  const double ax = std::cos(p.theta_rad), ay = std::sin(p.theta_rad);
  const double cos_fov = std::cos(config_.fov_half_deg * kPi / 180.0);
  double e = config_.ambient_lux;
  for (const LightSource& l : world.lights()) {
    const double dx = l.x_m - p.x_m, dy = l.y_m - p.y_m, dz = l.height_m;
    const double d2 = dx * dx + dy * dy + dz * dz;
    if (d2 < 1e-6) continue;
    const double cos_off = (ax * dx + ay * dy) / std::sqrt(d2);
    if (cos_off < cos_fov) continue;
    const double horiz = std::hypot(dx, dy);
    const RayHit h = world.raycast(p.x_m, p.y_m, std::atan2(dy, dx), horiz, 1, false);
    if (h.hit && h.range_m < horiz) continue;  // a wall is in the way
    e += l.intensity_cd * cos_off / d2;
  }
  return e;
}

uint16_t LightSensor::read(const World& world, const Pose2& robot) {
  const double e = lux(world, robot);
  const double noisy = e * (1.0 + rng_.normal(0.0, config_.noise_frac));
  double v = noisy / config_.lux_full_scale;
  if (config_.inverted) v = 1.0 - std::clamp(v, 0.0, 1.0);
  return to_adc(v, config_.adc_max);
}

GroundSensor::GroundSensor(const GroundSensorConfig& config, const SensorMount& mount, Rng rng)
    : config_(config), mount_(mount), rng_(rng) {}

double GroundSensor::reflectance(const World& world, const Pose2& robot) const {
  const Pose2 p = mounted(robot, mount_);
  for (const TapeLine& t : world.tapes()) {
    const double vx = t.x1_m - t.x0_m, vy = t.y1_m - t.y0_m;
    const double len2 = vx * vx + vy * vy;
    const double u =
        len2 > 0.0 ? std::clamp(((p.x_m - t.x0_m) * vx + (p.y_m - t.y0_m) * vy) / len2, 0.0, 1.0)
                   : 0.0;
    const double d = std::hypot(p.x_m - (t.x0_m + u * vx), p.y_m - (t.y0_m + u * vy));
    if (d <= 0.5 * t.width_m) return config_.tape_reflectance;
  }
  return config_.floor_reflectance;
}

uint16_t GroundSensor::read(const World& world, const Pose2& robot) {
  const double r = reflectance(world, robot) + rng_.normal(0.0, config_.noise);
  return to_adc(1.0 - r, config_.adc_max);
}

}  // namespace sim
}  // namespace hm
