// The plant: what a firmware target (the native app in lockstep, or the AVR image in simavr)
// drives and senses, in one place for both. The simulated robot in its world, the motor and servo
// commands applied to it, the schedules on which the floor sensors (ADC) and the IMU are sampled,
// the HC-SR04 echo timing and the frame conversion between the world and the firmware's map
// frame (its start pose). No firmware include: a target translates its own registers or board
// state into DriveCommand and back.
#pragma once

#include <cstdint>
#include <memory>

#include "hm/bridge/geometry/geometry.hpp"
#include "hm/sim/robot_config.hpp"
#include "hm/sim/sensor_log.hpp"
#include "hm/sim/world.hpp"

namespace hm::sim {

/// Delay from the trigger's falling edge to the HC-SR04's echo rising edge (its 8-cycle 40 kHz
/// burst plus the module's start-up), us.
constexpr uint32_t kEchoRiseDelayUs = 460;
/// Period at which the floor sensors are sampled into the ADC (the firmware's sense task), us.
constexpr uint64_t kFloorAdcPeriodUs = 10000;

/// The firmware's map frame: its origin and x axis are the robot's start pose in the world.
struct MapFrame {
  Pose2 origin_world;  ///< start pose, world frame

  /// World pose -> map frame (heading wrapped to [-pi, pi)).
  Pose2 to_map(const Pose2& world) const { return geo::relative(origin_world, world); }
  /// Map-frame pose -> world frame (heading wrapped to [-pi, pi)).
  Pose2 to_world(const Pose2& map) const { return geo::compose(origin_world, map); }
};

/// What the firmware commands, as fractions and angles (a target decodes its registers into it).
struct DriveCommand {
  double left_duty = 0.0;   ///< left motor duty, -1..1 (positive drives forward)
  double right_duty = 0.0;  ///< right motor duty, -1..1
  double servo_rad =
      0.0;  ///< sonar servo target, rad (0 = ahead, CCW positive); ignored without a servo
};

/// The light and ground sensors as the firmware's 10-bit ADC sees them.
struct FloorAdc {
  uint16_t counts[3] = {0, 0, 0};  ///< light left, light right, ground; 0..1023
};

/// The robot in its world, with the sampling schedules every target shares.
class Plant {
 public:
  /// Places @p robot at @p start_world in @p world (which must outlive the plant); every random
  /// stream is seeded from @p seed. Throws SimError when the start pose collides.
  Plant(const World& world, const RobotConfig& robot, const Pose2& start_world, uint64_t seed);

  /// Applies @p cmd and advances the body and the servo by @p dt_us (> 0) of simulated time.
  void drive(const DriveCommand& cmd, uint32_t dt_us);
  /// Fires sonar @p index at @p t_us (simulated us) from the current pose and servo angle. The
  /// caller checks index < robot().sonars.size().
  SonarReading fire_sonar(uint8_t index, uint64_t t_us);
  /// The floor sensors at @p now_us when a sample is due (every kFloorAdcPeriodUs, robots with
  /// light or ground sensors only): fills @p out and returns true; else false.
  bool sample_floor(uint64_t now_us, FloorAdc& out);
  /// One IMU sample at @p now_us when one is due (the gyro and accelerometer at the gyro rate,
  /// the magnetometer at its own rate, has_mag set): fills @p out and returns true; false when
  /// none is due or the robot has no IMU.
  bool sample_imu(uint64_t now_us, ImuRecord& out);

  /// The simulated robot (true pose, encoders, collisions, distance).
  SimRobot& robot() { return *robot_; }
  const SimRobot& robot() const { return *robot_; }
  /// The world the robot is in.
  const World& world() const { return world_; }
  /// The firmware's map frame (origin = start pose).
  const MapFrame& frame() const { return frame_; }
  /// True pose in the map frame.
  Pose2 true_pose_map() const { return frame_.to_map(robot_->body.pose()); }

 private:
  const World& world_;
  std::unique_ptr<SimRobot> robot_;
  MapFrame frame_;
  uint64_t next_adc_us_ = 0;
  uint64_t next_gyro_us_ = 0;
  uint64_t next_mag_us_ = 0;
};

/// @p v on a 0..@p adc_max scale as a 10-bit ADC count (rounded, at most 1023; 0 when adc_max is
/// 0).
uint16_t adc_10bit(uint16_t v, uint16_t adc_max);

}  // namespace hm::sim
