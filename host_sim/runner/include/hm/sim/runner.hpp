// Lockstep runner: the real firmware app (hm_app on hm_host_hal), the simulated world and robot
// (hm_sim_world) and a link peer (the in-process BridgeCore, a pseudo-terminal, or a scripted
// command stream) advanced together on one simulated clock. Every input the firmware sees can be
// recorded to sensors.csv and replayed from it instead of the world.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hm/sim/plant.hpp"
#include "hm/sim/robot_config.hpp"
#include "hm/sim/sensor_log.hpp"
#include "hm/sim/uart_wire.hpp"
#include "hm/sim/world.hpp"

namespace hm::sim {

/// Drive geometry the firmware was compiled with (HM_CFG_APP_* in mcu/app/app_config.hpp).
struct FirmwareGeometry {
  double wheel_diameter_m;
  double base_width_m;
  double counts_per_wheel_rev;
  int sonar_count;
  bool sonar_sweep;
  bool quadrature;
  double sonar_ring_m;
  double ground_sensor_fwd_m;
  int cell_mm;
};
/// The geometry of this build.
FirmwareGeometry firmware_geometry();

/// Checks that @p robot can run on this firmware build (sonar count and layout, encoder type).
/// Returns "" when it can, else one sentence saying what differs and what the build has.
std::string firmware_compatibility(const RobotConfig& robot);
/// Replaces the drive geometry of @p robot (wheel diameter, base width, counts per wheel turn) by
/// the firmware's, keeping its top speed and its relative errors; returns a note describing the
/// change ("" when the geometry already matched).
std::string adapt_drive_to_firmware(RobotConfig& robot);

/// Something the firmware's UART talks to. Both calls happen once per step.
class LinkPeer {
 public:
  virtual ~LinkPeer() = default;
  /// Bytes the firmware sent during the step ending at now_s (s of simulated time).
  virtual void from_firmware(const uint8_t* data, size_t n, double now_s) = 0;
  /// Appends bytes the peer wants to send to the firmware at now_s.
  virtual void to_firmware(double now_s, std::vector<uint8_t>& out) = 0;
};

/// Runner settings.
struct RunnerOptions {
  uint64_t seed = 1;            ///< seeds every random stream of the robot
  uint32_t step_us = 1000;      ///< lockstep period, us (100..1000)
  double max_sim_s = 900.0;     ///< stop after this much simulated time
  bool record = true;           ///< keep the sensor log (sensors.csv)
  double trajectory_period_s = 0.1;  ///< trajectory sample period
  double progress_period_s = 10.0;   ///< progress callback period (simulated s); 0 = never
  bool realtime = false;        ///< pace the loop to the wall clock (pty mode, --realtime-factor)
  double realtime_factor = 1.0;  ///< with realtime: simulated s per wall-clock s (> 0; 1 = real time)
};

/// One trajectory sample: true pose (map frame = the firmware's start frame; world frame too),
/// the estimate from the link peer (fused) and the firmware's own odometry.
struct TrajectorySample {
  double t_s = 0.0;
  Pose2 true_map;
  Pose2 true_world;
  Pose2 estimate;
  bool has_estimate = false;
  Pose2 firmware;
};

/// Why run() returned.
enum class StopReason { MaxTime, Done, ReplayEnd, Interrupted, Watchdog, ReplayDiverged };
/// "max-sim-s", "done", "replay-end", "interrupted", "watchdog", "replay-diverged".
const char* stop_reason_name(StopReason r);

/// The lockstep loop. Owns the firmware (a process-wide singleton: one Runner at a time).
class Runner {
 public:
  /// Simulated world: the robot (the plant) is placed at the world's start pose (SimError when it has none or
  /// it collides). world and robot must outlive the runner. The firmware is reset and booted.
  Runner(const World& world, const RobotConfig& robot, const RunnerOptions& opt);
  /// Replay: inputs come from @p log (its header's step_us wins over opt.step_us). @p world may be
  /// null (then the trajectory has no truth).
  Runner(const SensorLog& log, const World* world, const RunnerOptions& opt);
  ~Runner();
  Runner(const Runner&) = delete;
  Runner& operator=(const Runner&) = delete;

  /// Connects the firmware UART to @p peer (not owned; null = nothing listens).
  void set_peer(LinkPeer* peer) { peer_ = peer; }
  /// Called at each step after the firmware ran; return true to stop (reason Done).
  void set_stop_check(std::function<bool(double now_s)> f) { stop_check_ = std::move(f); }
  /// Called every progress_period_s of simulated time.
  void set_progress(std::function<void(double now_s)> f) { progress_ = std::move(f); }
  /// IMU sample sink (called at the IMU rates; sim mode draws them from the model, replay from the
  /// log).
  void set_imu_sink(std::function<void(const ImuRecord&)> f) { imu_sink_ = std::move(f); }
  /// Landmarks for the firmware from the world's tape lines (map frame), axis-aligned ones only.
  /// Returns how many were set.
  int set_landmarks_from_world();

  /// Advances one step. Returns false when the run is over (see stop_reason()).
  bool step();
  /// Steps until over. Returns the reason.
  StopReason run();
  /// Asks run() to stop at the next step (signal handlers may call it).
  void interrupt() { interrupted_ = true; }
  /// Resets the firmware now, as the board would after a watchdog reset (@p watchdog) or a power
  /// cycle: the board's RAM, clock (back to 0), UART buffers and pending echoes are lost, the
  /// encoder registers keep their counts, and the app boots again (Hello and a Boot StatusLog with
  /// that reset cause). Bytes already on the wire to the firmware still arrive. Sim mode only
  /// (SimError in replay, whose log cannot hold a reset).
  void reset_firmware(bool watchdog);
  /// Firmware resets done by reset_firmware().
  uint32_t firmware_resets() const { return firmware_resets_; }

  StopReason stop_reason() const { return reason_; }
  /// Simulated time, s / us.
  double now_s() const { return static_cast<double>(now_us_) * 1e-6; }
  uint64_t now_us() const { return now_us_; }
  /// True in sim mode (a world and a robot body exist).
  bool simulated() const { return plant_ != nullptr; }
  /// The robot (sim mode only; null in replay).
  const SimRobot* robot() const { return plant_ ? &plant_->robot() : nullptr; }
  /// Start pose in the world frame (the firmware's map frame origin).
  const Pose2& start_world() const { return frame_.origin_world; }
  /// World -> map frame (the firmware's start frame) and back.
  Pose2 world_to_map(const Pose2& p) const { return frame_.to_map(p); }
  Pose2 map_to_world(const Pose2& p) const { return frame_.to_world(p); }
  /// Truth in the map frame (sim mode; zero pose in replay).
  Pose2 true_pose_map() const;
  /// Samples so far.
  const std::vector<TrajectorySample>& trajectory() const { return trajectory_; }
  /// Sets the function giving the peer's estimate for trajectory samples.
  void set_estimate_source(std::function<bool(Pose2&)> f) { estimate_ = std::move(f); }
  /// The sensor log recorded so far (sim mode with record) or being replayed.
  const SensorLog& log() const { return log_; }
  SensorLog& log() { return log_; }
  /// Replay: first divergence ("" when none).
  const std::string& replay_error() const { return replay_error_; }
  /// Echo pulses injected, sonar timeouts injected, bytes moved each way.
  uint64_t echoes() const { return echoes_; }
  uint64_t timeouts() const { return timeouts_; }
  uint64_t bytes_to_peer() const { return wire_.bytes_up(); }
  uint64_t bytes_to_firmware() const { return wire_.bytes_down(); }
  /// Wall-clock seconds spent in step() so far.
  double wall_s() const;

 private:
  void boot();
  void on_trigger_fall(uint8_t sensor, uint32_t fall_us);
  void apply_world_inputs(uint32_t dt_us);
  void apply_replay_inputs();
  void sample_imu();
  void move_uart(double now_s);
  void sample_trajectory();

  RunnerOptions opt_;
  const World* world_ = nullptr;
  std::unique_ptr<Plant> plant_;  // null in replay
  MapFrame frame_;
  bool replay_ = false;
  SensorLog log_;
  size_t replay_pos_ = 0;        // next non-sonar record
  size_t replay_sonar_pos_ = 0;  // next sonar record
  std::vector<size_t> replay_sonar_index_;
  uint64_t replay_end_us_ = 0;
  std::string replay_error_;

  LinkPeer* peer_ = nullptr;
  std::function<bool(double)> stop_check_;
  std::function<void(double)> progress_;
  std::function<void(const ImuRecord&)> imu_sink_;
  std::function<bool(Pose2&)> estimate_;

  UartWire wire_;
  uint64_t now_us_ = 0;
  uint64_t next_traj_us_ = 0;
  uint64_t next_progress_us_ = 0;
  uint32_t encoder_reads_ = 0;
  uint64_t echoes_ = 0;
  uint64_t timeouts_ = 0;
  uint32_t firmware_resets_ = 0;
  std::vector<TrajectorySample> trajectory_;
  StopReason reason_ = StopReason::MaxTime;
  bool over_ = false;
  volatile bool interrupted_ = false;
  double wall_accum_s_ = 0.0;
  double wall_start_s_ = 0.0;
  double pace_origin_wall_s_ = -1.0;
};

}  // namespace hm::sim
