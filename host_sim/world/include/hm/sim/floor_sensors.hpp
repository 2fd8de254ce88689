// Handy Board extras: light sensors (inverse-square point lights) and a ground reflectance sensor
// that sees dark tape lines on the floor.
#pragma once

#include <cstdint>

#include "hm/sim/rng.hpp"
#include "hm/sim/world.hpp"

namespace hm {
namespace sim {

/// Where a light or ground sensor sits on the robot.
struct SensorMount {
  double x_m = 0.0;      ///< forward of the robot centre
  double y_m = 0.0;      ///< left of the robot centre
  double yaw_rad = 0.0;  ///< viewing axis (light sensors), relative to the robot heading
};

/// Light sensor parameters (photocell behind a divider into an ADC).
struct LightSensorConfig {
  double ambient_lux = 50.0;
  double fov_half_deg = 60.0;      ///< no light from farther off-axis
  double noise_frac = 0.02;        ///< reading noise sigma as a fraction of the illuminance
  double lux_full_scale = 1000.0;  ///< illuminance that reads as adc_max (before inversion)
  uint16_t adc_max = 255;          ///< the Handy Board's 8-bit ADC
  bool inverted = true;            ///< photocell pull-up: brighter reads lower
};

/// One light sensor.
class LightSensor {
 public:
  /// config: shared parameters; mount: where it sits; rng: its own random stream.
  LightSensor(const LightSensorConfig& config, const SensorMount& mount, Rng rng);
  /// Noise-free illuminance, lux: ambient + sum over the world's lights of
  /// intensity * cos(angle off axis) / distance^2 (3-D distance), lights hidden by walls excluded.
  double lux(const World& world, const Pose2& robot) const;
  /// ADC reading 0..adc_max with noise.
  uint16_t read(const World& world, const Pose2& robot);

 private:
  LightSensorConfig config_;
  SensorMount mount_;
  Rng rng_;
};

/// Ground reflectance sensor parameters (IR LED + phototransistor looking down).
struct GroundSensorConfig {
  double floor_reflectance = 0.8;
  double tape_reflectance = 0.1;
  double noise = 0.01;     ///< reflectance noise sigma
  uint16_t adc_max = 255;  ///< dark reads high: adc = adc_max * (1 - reflectance)
};

/// One ground sensor.
class GroundSensor {
 public:
  /// config: parameters; mount: where the spot is (yaw unused); rng: its own random stream.
  GroundSensor(const GroundSensorConfig& config, const SensorMount& mount, Rng rng);
  /// Noise-free reflectance under the sensor: tape_reflectance on a tape line, else floor.
  double reflectance(const World& world, const Pose2& robot) const;
  /// ADC reading 0..adc_max with noise.
  uint16_t read(const World& world, const Pose2& robot);

 private:
  GroundSensorConfig config_;
  SensorMount mount_;
  Rng rng_;
};

}  // namespace sim
}  // namespace hm
