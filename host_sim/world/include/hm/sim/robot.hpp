// Differential-drive robot physics: motor lag, wheel slip, systematic odometry error, wall
// collisions and encoder signals; plus the hobby servo that sweeps the Handy Board's sonar.
#pragma once

#include <cstdint>
#include <vector>

#include "hm/sim/rng.hpp"
#include "hm/sim/world.hpp"

namespace hm {
namespace sim {

/// Encoder kind: quadrature (A and B, signed count) or one channel (count rises either way).
enum class EncoderType { Quadrature, SingleChannel };

/// Drive train parameters. Errors are fractions (0.01 = 1 %) of the nominal values the firmware
/// believes in; the simulated ground truth uses nominal * (1 + error).
struct DriveConfig {
  double wheel_diameter_m = 0.042;
  double base_width_m = 0.150;          ///< distance between the wheel contact points
  double robot_radius_m = 0.100;        ///< collision disc around the wheel-axle centre
  double counts_per_rev = 48.0;         ///< encoder transitions per turn of the encoder's shaft
  bool encoder_on_motor_shaft = false;  ///< true: counts_per_rev is per motor turn
  double gear_ratio = 48.0;             ///< motor turns per wheel turn
  double max_motor_rpm = 9600.0;        ///< motor speed at |duty| = 1
  double motor_tau_s = 0.05;            ///< first-order lag from duty to wheel speed
  EncoderType encoder = EncoderType::Quadrature;
  double left_diameter_error = 0.0;  ///< true left diameter = nominal * (1 + this)
  double right_diameter_error = 0.0;
  double base_width_error = 0.0;   ///< true base width = nominal * (1 + this)
  double slip_sigma_sqrt_m = 0.0;  ///< ground travel error sigma per wheel after 1 m, m/sqrt(m)
};

/// One encoder signal transition.
struct EncoderEdge {
  uint64_t t_us = 0;    ///< when it happened (interpolated within the physics step)
  uint8_t wheel = 0;    ///< 0 left, 1 right
  uint8_t channel = 0;  ///< 0 A, 1 B
  uint8_t level = 0;    ///< new level, 0 or 1
};

/// The simulated robot body. Time advances only through step(). Keeps a reference to the world,
/// which must outlive it.
class RobotSim {
 public:
  /// Throws SimError(world file, "robot start pose (x, y) overlaps a wall") when the collision
  /// disc at `start` touches a solid cell. rng: the drive's own stream (slip noise).
  RobotSim(const DriveConfig& config, const World& world, const Pose2& start, Rng rng);
  /// Motor commands, duty in [-1, 1] (clamped); positive drives forward.
  void set_duty(double left, double right);
  /// Advance by dt_us (> 0; 1000 us or less keeps the edge times accurate).
  void step(uint64_t dt_us);

  /// True pose of the axle centre, world frame (theta wrapped to [-pi, pi]).
  const Pose2& pose() const { return pose_; }
  /// Simulated time, us since construction.
  uint64_t now_us() const { return now_us_; }
  /// The parameters this robot was built with.
  const DriveConfig& config() const { return config_; }
  /// Forward speed and yaw rate of the body over the last step (m/s, rad/s).
  double v_m_s() const { return v_m_s_; }
  /// Yaw rate over the last step, rad/s (CCW positive).
  double omega_rad_s() const { return omega_rad_s_; }
  /// Forward acceleration over the last step, m/s^2.
  double a_forward_m_s2() const { return a_forward_m_s2_; }
  /// Wheel angular speed (0 left, 1 right), rad/s.
  double wheel_speed_rad_s(int wheel) const { return wheel_rad_s_[wheel]; }
  /// Encoder transitions per wheel turn (counts_per_rev, times gear_ratio if on the motor shaft).
  double counts_per_wheel_rev() const { return counts_per_wheel_rev_; }
  /// Encoder count: signed position for quadrature, number of transitions for single channel.
  int64_t encoder_count(int wheel) const { return count_[wheel]; }
  /// Signed encoder position in counts (forward positive), for either encoder type: what a
  /// single-channel encoder's firmware total should follow (it signs counts by the motor command).
  int64_t encoder_position(int wheel) const { return state_[wheel]; }
  /// Current level of an encoder channel (0 A, 1 B; B is always 0 for single channel).
  uint8_t encoder_level(int wheel, int channel) const;
  /// Edges since the last call, in time order (left before right at equal times).
  std::vector<EncoderEdge> take_edges();
  /// Number of separate wall contacts so far (pushing on against the same wall counts once).
  uint32_t collisions() const { return collisions_; }
  /// Ground distance travelled by the centre, m.
  double distance_m() const { return distance_m_; }

 private:
  void advance_encoder(int wheel, double d_counts, uint64_t t0_us, uint64_t dt_us);

  DriveConfig config_;
  const World& world_;
  Rng rng_;
  Pose2 pose_;
  uint64_t now_us_ = 0;
  double duty_[2] = {0.0, 0.0};
  double wheel_rad_s_[2] = {0.0, 0.0};
  double counts_per_wheel_rev_;
  double max_wheel_rad_s_;
  double position_counts_[2] = {0.0, 0.0};
  int64_t state_[2] = {0, 0};  ///< floor(position_counts_)
  int64_t count_[2] = {0, 0};
  std::vector<EncoderEdge> edges_;
  double v_m_s_ = 0.0, omega_rad_s_ = 0.0, a_forward_m_s2_ = 0.0;
  uint32_t collisions_ = 0;
  bool touching_ = false;
  double distance_m_ = 0.0;
};

/// Hobby servo limits and speed.
struct ServoConfig {
  double min_deg = -90.0;
  double max_deg = 90.0;
  double slew_deg_s = 300.0;  ///< a typical SG90 moves 60 degrees in 0.1-0.2 s
};

/// A position servo: follows its target at the slew rate.
class Servo {
 public:
  /// Starts at 0 rad with target 0.
  explicit Servo(const ServoConfig& config) : config_(config) {}
  /// Commanded angle, radians (clamped to the limits).
  void set_target_rad(double target_rad);
  /// Advance by dt_us.
  void step(uint64_t dt_us);
  /// Current horn angle, rad (0 = straight ahead, CCW positive).
  double angle_rad() const { return angle_rad_; }
  /// Last commanded angle after clamping, rad.
  double target_rad() const { return target_rad_; }

 private:
  ServoConfig config_;
  double angle_rad_ = 0.0;
  double target_rad_ = 0.0;
};

}  // namespace sim
}  // namespace hm
