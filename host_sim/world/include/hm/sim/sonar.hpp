// HC-SR04 ultrasonic ranger model: beam cone, specular loss, range-proportional noise, crosstalk.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "hm/sim/rng.hpp"
#include "hm/sim/world.hpp"

namespace hm {
namespace sim {

/// Parameters of one HC-SR04 (all sensors of a robot share them).
struct SonarConfig {
  double cone_full_deg = 30.0;           ///< full beam angle; the thesis measured 20-33 degrees
  int rays = 9;                          ///< rays spread evenly across the cone (1 = axis only)
  double critical_angle_deg = 30.0;      ///< a ray hitting at a larger incidence returns no echo
  double noise_frac = 0.03;              ///< range noise sigma as a fraction of the range
  double min_range_m = 0.02;             ///< closer targets read as this range
  double max_range_m = 4.0;              ///< farther targets give no echo
  double temperature_c = 20.0;           ///< air temperature for the speed of sound
  uint32_t timeout_us = 38000;           ///< echo pulse width reported when there is no echo
  bool crosstalk = false;                ///< let a neighbour's echo be heard (see SonarBank)
  uint32_t crosstalk_window_us = 30000;  ///< neighbours that fired less than this before us count
  double crosstalk_max_sep_deg = 60.0;   ///< only neighbours whose axes are this close count
  int normal_window_cells = 5;           ///< wall normal window radius, cells (World::raycast)
};

/// One measurement.
struct SonarReading {
  bool echo = false;           ///< false: timeout (no echo within max range)
  double range_m = 0.0;        ///< measured range (noise included); 0 when !echo
  uint32_t echo_us = 0;        ///< echo pulse width to inject (timeout_us when !echo)
  double true_range_m = 0.0;   ///< noise-free range of the winning ray; 0 when !echo
  double incidence_rad = 0.0;  ///< incidence angle of the winning ray
  bool crosstalk = false;      ///< the echo came from a neighbour's ping
};

/// Speed of sound in air at temperature_c (degrees Celsius), m/s: 331.3 * sqrt(1 + T / 273.15).
double speed_of_sound_m_s(double temperature_c);

/// A single HC-SR04 without neighbours.
class SonarModel {
 public:
  /// config: sensor parameters; rng: this sensor's own random stream.
  SonarModel(const SonarConfig& config, Rng rng);
  /// Ping from world pose `sensor` (position and beam axis). Never fails; no echo is a reading.
  SonarReading ping(const World& world, const Pose2& sensor);
  /// Noise-free geometry: the nearest echoing ray's range and incidence; false when no ray echoes.
  bool geometric_echo(const World& world, const Pose2& sensor, double& range_m,
                      double& incidence_rad) const;
  /// Echo pulse width in us for a range in metres (round trip at the configured temperature).
  uint32_t echo_us_for(double range_m) const;
  /// The parameters this sensor was built with.
  const SonarConfig& config() const { return config_; }

 private:
  SonarConfig config_;
  Rng rng_;
  double c_m_s_;
};

/// Where a sonar sits on the robot.
struct SonarMount {
  double x_m = 0.0;       ///< forward of the robot centre
  double y_m = 0.0;       ///< left of the robot centre
  double yaw_rad = 0.0;   ///< beam axis relative to the robot heading (CCW)
  bool on_servo = false;  ///< the servo angle is added to yaw_rad
};

/// A robot's sonars with optional crosstalk: when sensor i fires at t and a neighbour j (axes at
/// most crosstalk_max_sep_deg apart) fired at t_j with t - t_j < crosstalk_window_us, j's echo,
/// arriving at t_j + echo_us_j, is heard by i if it comes before i's own echo.
class SonarBank {
 public:
  /// mounts: one per sensor; rng: stream for the bank (each sensor gets a sub-stream).
  SonarBank(const SonarConfig& config, std::vector<SonarMount> mounts, Rng rng);
  /// Number of sensors.
  size_t size() const { return mounts_.size(); }
  /// Mount of sensor i (< size()).
  const SonarMount& mount(size_t i) const { return mounts_[i]; }
  /// World pose of sensor i with the robot at `robot` and the servo at servo_rad.
  Pose2 sensor_pose(size_t i, const Pose2& robot, double servo_rad = 0.0) const;
  /// Fire sensor i (< size()) at now_us. Readings are recorded for the crosstalk of later pings.
  SonarReading fire(size_t i, uint64_t now_us, const World& world, const Pose2& robot,
                    double servo_rad = 0.0);

 private:
  struct Shot {
    bool fired = false;
    uint64_t t_us = 0;
    bool echo = false;
    uint32_t echo_us = 0;
  };
  SonarConfig config_;
  std::vector<SonarMount> mounts_;
  std::vector<SonarModel> models_;
  std::vector<Shot> last_;
};

}  // namespace sim
}  // namespace hm
