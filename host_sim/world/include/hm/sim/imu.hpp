// MPU-9250-class IMU model: gyro z with bias, bias random walk and white noise; accelerometer;
// magnetometer in an indoor field (earth field plus a spatially varying disturbance).
#pragma once

#include <cstdint>
#include <vector>

#include "hm/sim/rng.hpp"
#include "hm/sim/world.hpp"

namespace hm {
namespace sim {

/// IMU noise and rates. Defaults are MPU-9250 datasheet class values.
struct ImuConfig {
  double gyro_rate_hz = 200.0;  ///< the runner samples at these rates
  double accel_rate_hz = 200.0;
  double mag_rate_hz = 50.0;
  double gyro_bias_sigma_rad_s = 0.01;      ///< initial bias ~ N(0, this)
  double gyro_bias_rw_rad_s_sqrt_s = 2e-5;  ///< bias random walk density, rad/s per sqrt(s)
  double gyro_noise_rad_s = 0.002;          ///< white noise sigma per sample
  double accel_bias_sigma_m_s2 = 0.05;
  double accel_noise_m_s2 = 0.03;
  double mag_noise_ut = 0.3;
  double earth_horizontal_ut = 20.0;      ///< horizontal earth field
  double earth_vertical_ut = -44.0;       ///< +z up (negative: field points down, north hemisphere)
  double north_rad = 1.5707963267948966;  ///< world-frame direction of magnetic north
  int disturbance_sources = 12;           ///< Gaussian blobs spread over the map
  double disturbance_ut = 10.0;           ///< sigma of each blob's peak vector components
  double disturbance_scale_m = 0.5;       ///< blob radius (sigma), metres
};

/// A 3-vector in the body frame (x forward, y left, z up) or world frame.
struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

/// Kinematic truth the IMU samples (RobotSim provides all of it).
struct ImuTruth {
  Pose2 pose;
  double v_m_s = 0.0;
  double omega_rad_s = 0.0;
  double a_forward_m_s2 = 0.0;
};

/// The IMU. Each sensor advances its own noise state; call at the configured rates.
class Imu {
 public:
  /// world: sets where the disturbance sources lie; rng: the IMU's own stream.
  Imu(const ImuConfig& config, const World& world, Rng rng);
  /// Gyro z at t_us (rad/s, CCW positive); advances the bias random walk since the last call.
  double gyro_z_rad_s(uint64_t t_us, const ImuTruth& truth);
  /// Specific force, body frame, m/s^2 (at rest: z = +9.80665).
  Vec3 accel_m_s2(const ImuTruth& truth);
  /// Magnetic field, body frame, microtesla.
  Vec3 mag_ut(const ImuTruth& truth);
  /// Noise-free field at a world point (earth + disturbance), world frame, microtesla.
  Vec3 field_world_ut(double x_m, double y_m) const;
  /// Current gyro bias, rad/s.
  double gyro_bias_rad_s() const { return gyro_bias_rad_s_; }
  /// The parameters this IMU was built with.
  const ImuConfig& config() const { return config_; }

 private:
  struct Blob {
    double x_m, y_m, sigma_m;
    Vec3 peak_ut;
  };
  ImuConfig config_;
  Rng rng_;
  double gyro_bias_rad_s_;
  Vec3 accel_bias_m_s2_;
  bool gyro_started_ = false;
  uint64_t gyro_last_us_ = 0;
  double gyro_last_theta_rad_ = 0.0;  // true heading at the last gyro sample
  std::vector<Blob> blobs_;
};

}  // namespace sim
}  // namespace hm
