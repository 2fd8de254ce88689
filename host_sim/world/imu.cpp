// IMU model (see imu.hpp).
#include "hm/sim/imu.hpp"

#include <cmath>

namespace hm {
namespace sim {

namespace {
constexpr double kGravity_m_s2 = 9.80665;
using geo::kPi;
}  // namespace

Imu::Imu(const ImuConfig& config, const World& world, Rng rng) : config_(config), rng_(rng) {
  gyro_bias_rad_s_ = rng_.normal(0.0, config_.gyro_bias_sigma_rad_s);
  accel_bias_m_s2_.x = rng_.normal(0.0, config_.accel_bias_sigma_m_s2);
  accel_bias_m_s2_.y = rng_.normal(0.0, config_.accel_bias_sigma_m_s2);
  accel_bias_m_s2_.z = rng_.normal(0.0, config_.accel_bias_sigma_m_s2);
  const double w_m = world.width_cells() * world.resolution_m();
  const double h_m = world.height_cells() * world.resolution_m();
  for (int i = 0; i < config_.disturbance_sources; ++i) {
    Blob b;
    double mx = rng_.uniform(0.0, w_m), my = rng_.uniform(0.0, h_m);
    world.map_to_world(mx, my, b.x_m, b.y_m);
    b.sigma_m = config_.disturbance_scale_m * rng_.uniform(0.5, 1.5);
    b.peak_ut.x = rng_.normal(0.0, config_.disturbance_ut);
    b.peak_ut.y = rng_.normal(0.0, config_.disturbance_ut);
    b.peak_ut.z = rng_.normal(0.0, config_.disturbance_ut);
    blobs_.push_back(b);
  }
}

double Imu::gyro_z_rad_s(uint64_t t_us, const ImuTruth& truth) {
  // The rate is the mean since the previous sample (the output of a MEMS gyro's low-pass
  // filter), not the rate of the last physics step: wheel slip makes the step rates jitter, and a
  // point sample would miss the rotation between samples that a real gyro does see.
  double rate_rad_s = truth.omega_rad_s;
  if (gyro_started_ && t_us > gyro_last_us_) {
    const double dt = static_cast<double>(t_us - gyro_last_us_) * 1e-6;
    gyro_bias_rad_s_ += rng_.normal(0.0, config_.gyro_bias_rw_rad_s_sqrt_s * std::sqrt(dt));
    rate_rad_s = std::remainder(truth.pose.theta_rad - gyro_last_theta_rad_, 2.0 * kPi) / dt;
  }
  gyro_started_ = true;
  gyro_last_us_ = t_us;
  gyro_last_theta_rad_ = truth.pose.theta_rad;
  return rate_rad_s + gyro_bias_rad_s_ + rng_.normal(0.0, config_.gyro_noise_rad_s);
}

Vec3 Imu::accel_m_s2(const ImuTruth& truth) {
  Vec3 a;
  a.x = truth.a_forward_m_s2 + accel_bias_m_s2_.x + rng_.normal(0.0, config_.accel_noise_m_s2);
  a.y = truth.v_m_s * truth.omega_rad_s + accel_bias_m_s2_.y +
        rng_.normal(0.0, config_.accel_noise_m_s2);
  a.z = kGravity_m_s2 + accel_bias_m_s2_.z + rng_.normal(0.0, config_.accel_noise_m_s2);
  return a;
}

Vec3 Imu::field_world_ut(double x_m, double y_m) const {
  Vec3 f;
  f.x = config_.earth_horizontal_ut * std::cos(config_.north_rad);
  f.y = config_.earth_horizontal_ut * std::sin(config_.north_rad);
  f.z = config_.earth_vertical_ut;
  for (const Blob& b : blobs_) {
    const double d2 = (x_m - b.x_m) * (x_m - b.x_m) + (y_m - b.y_m) * (y_m - b.y_m);
    const double g = std::exp(-0.5 * d2 / (b.sigma_m * b.sigma_m));
    f.x += g * b.peak_ut.x;
    f.y += g * b.peak_ut.y;
    f.z += g * b.peak_ut.z;
  }
  return f;
}

Vec3 Imu::mag_ut(const ImuTruth& truth) {
  const Vec3 f = field_world_ut(truth.pose.x_m, truth.pose.y_m);
  const double c = std::cos(truth.pose.theta_rad), s = std::sin(truth.pose.theta_rad);
  Vec3 m;
  m.x = c * f.x + s * f.y + rng_.normal(0.0, config_.mag_noise_ut);
  m.y = -s * f.x + c * f.y + rng_.normal(0.0, config_.mag_noise_ut);
  m.z = f.z + rng_.normal(0.0, config_.mag_noise_ut);
  return m;
}

}  // namespace sim
}  // namespace hm

// Notes
// - The robot stays level, so gravity is all on z and the body rotates only about z.
// - Lateral specific force of a body on a curve is v * omega (centripetal).
// - Indoor disturbance: steel furniture and wiring bend the field over tens of centimetres; a sum
//   of Gaussian blobs with random 3-D peak vectors, placed from the seed, gives such a smooth,
//   repeatable field whose heading error varies from place to place.
