// Robot descriptions (YAML files under host_sim/robots/) and the assembled simulated robot.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hm/sim/floor_sensors.hpp"
#include "hm/sim/imu.hpp"
#include "hm/sim/robot.hpp"
#include "hm/sim/sonar.hpp"
#include "hm/sim/world.hpp"

namespace hm {
namespace sim {

/// Everything that describes one robot. Angles in the YAML are degrees (keys end in _deg).
struct RobotConfig {
  std::string name;
  DriveConfig drive;
  SonarConfig sonar;
  std::vector<SonarMount> sonars;
  bool has_servo = false;
  ServoConfig servo;
  bool has_imu = false;
  ImuConfig imu;
  LightSensorConfig light;
  std::vector<SensorMount> light_sensors;
  GroundSensorConfig ground;
  std::vector<SensorMount> ground_sensors;
};

/// The preset names load_robot accepts: "thesis", "thesis_ideal" (thesis without errors),
/// "handyboard".
std::vector<std::string> robot_preset_names();
/// Folder holding <preset>.yaml (host_sim/robots in the source tree).
std::string default_robots_dir();
/// Parse a robot YAML. Throws SimError naming the file: cannot open, bad YAML, unknown key,
/// missing key, bad value (with the key's path, e.g. 'drive.wheel_diameter_m').
RobotConfig load_robot_config(const std::string& path);
/// name_or_path: a preset name (loaded from robots_dir) or a path to a YAML file (anything with a
/// '/' or ending in .yaml). Throws SimError("<name>", "unknown robot preset (known: thesis,
/// handyboard)") for other names, or the load_robot_config errors.
RobotConfig load_robot(const std::string& name_or_path,
                       const std::string& robots_dir = default_robots_dir());

/// One simulated robot in a world: body, sonars, servo, IMU, floor sensors, each with its own
/// random stream derived from `seed` (so adding a sensor does not disturb the others).
/// The world must outlive the robot (the body keeps a reference to it).
struct SimRobot {
  /// Throws SimError when the start pose collides (see RobotSim).
  SimRobot(const RobotConfig& config, const World& world, const Pose2& start, uint64_t seed);
  /// Advance body and servo by dt_us (sensors are sampled by the caller at their own times).
  void step(uint64_t dt_us);
  RobotConfig config;
  RobotSim body;
  SonarBank sonars;
  Servo servo;
  std::unique_ptr<Imu> imu;  ///< null when the config has no IMU
  std::vector<LightSensor> lights;
  std::vector<GroundSensor> grounds;
  /// IMU truth from the body's current state.
  ImuTruth truth() const;
};

}  // namespace sim
}  // namespace hm
