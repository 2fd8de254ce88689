// Lockstep runner: the real firmware app (hm_app on hm_host_hal) and the plant (hm_sim_plant: the
// simulated robot in its world) advanced together on one simulated clock, the firmware's UART
// connected to a link peer (the in-process BridgeCore, a pseudo-terminal, or a scripted command
// stream). Every input the firmware sees can be recorded to sensors.csv and replayed from it
// instead of the plant. A FirmwareTarget: the run pipeline (run_loop, run_pipeline) drives it.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "hm/sim/firmware_target.hpp"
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
/// Loads robot preset or YAML @p name for this firmware build: checked (firmware_compatibility)
/// and its drive adapted (adapt_drive_to_firmware; the note is printed as "<program>: note: ..."
/// and returned in @p note). Returns kExitOk, kExitUsage (unknown preset, incompatible robot) or
/// kExitRuntime (bad robot file), after printing "<program>: <why>" to @p err.
int load_robot_for_firmware(const std::string& name, const std::string& program, RobotConfig& robot,
                            std::string& note, std::FILE* err);

/// Runner settings.
struct RunnerOptions {
  uint64_t seed = 1;        ///< seeds every random stream of the robot
  uint32_t step_us = 1000;  ///< lockstep period, us (100..1000)
  double max_sim_s = std::numeric_limits<double>::infinity();  ///< stop (MaxTime) after this much
                                                               ///< simulated time; the run loop
                                                               ///< usually owns the length instead
  bool record = true;  ///< keep the sensor log (sensors.csv)
};

/// The lockstep runner. Owns the firmware (a process-wide singleton: one Runner at a time).
class Runner final : public FirmwareTarget {
 public:
  /// Simulated world: the robot is placed at the world's start pose (SimError when it has none or
  /// it collides). world and robot must outlive the runner. The firmware is reset and booted.
  Runner(const World& world, const RobotConfig& robot, const RunnerOptions& opt);
  /// Replay: inputs come from @p log (its header's step_us wins over opt.step_us). @p world may be
  /// null (then the trajectory has no truth).
  Runner(const SensorLog& log, const World* world, const RunnerOptions& opt);
  ~Runner() override;
  Runner(const Runner&) = delete;
  Runner& operator=(const Runner&) = delete;

  void set_peer(LinkPeer* peer) override { peer_ = peer; }
  /// IMU samples: sim mode draws them from the plant, replay from the log.
  void set_imu_sink(std::function<void(const ImuRecord&)> f) override { imu_sink_ = std::move(f); }
  /// Landmarks for the firmware from the world's tape lines (map frame), axis-aligned ones only.
  /// Returns how many were set.
  int set_landmarks_from_world();

  /// Advances one step. Returns false when the run is over: watchdog, replay end or divergence,
  /// max_sim_s (see stop_reason()).
  bool step() override;
  void finish(StopReason why) override;
  /// Steps until over. Returns the reason.
  StopReason run();
  /// Resets the firmware now, as the board would after a watchdog reset (@p watchdog) or a power
  /// cycle: the board's RAM, clock (back to 0), UART buffers and pending echoes are lost, the
  /// encoder registers keep their counts, and the app boots again (Hello and a Boot StatusLog with
  /// that reset cause). Bytes already on the wire to the firmware still arrive. Sim mode only
  /// (SimError in replay, whose log cannot hold a reset).
  void reset_firmware(bool watchdog);
  /// Firmware resets done by reset_firmware().
  uint32_t firmware_resets() const { return firmware_resets_; }

  StopReason stop_reason() const override { return reason_; }
  /// The replay's first divergence for ReplayDiverged ("" otherwise).
  std::string stop_detail() const override { return replay_error_; }
  /// Simulated time, us.
  uint64_t now_us() const override { return now_us_; }
  /// True in sim mode (a world and a robot body exist).
  bool simulated() const { return plant_ != nullptr; }
  /// The robot (sim mode only; null in replay).
  const SimRobot* robot() const override { return plant_ ? &plant_->robot() : nullptr; }
  const MapFrame& frame() const override { return frame_; }
  /// The firmware's odometry (AppStatus), map frame.
  Pose2 firmware_pose() const override;
  /// The natively built firmware's window (app_window(); false in a build without the grid).
  bool firmware_window(int16_t& origin_x_cells, int16_t& origin_y_cells, uint8_t& w_cells,
                       uint8_t& h_cells) const override;
  uint8_t firmware_window_code(int16_t x_cells, int16_t y_cells) const override;
  /// Start pose in the world frame (the firmware's map frame origin).
  const Pose2& start_world() const { return frame_.origin_world; }
  /// World -> map frame (the firmware's start frame) and back.
  Pose2 world_to_map(const Pose2& p) const { return frame_.to_map(p); }
  Pose2 map_to_world(const Pose2& p) const { return frame_.to_world(p); }
  /// Truth in the map frame (sim mode; zero pose in replay).
  Pose2 true_pose_map() const { return plant_ ? plant_->true_pose_map() : Pose2{}; }

  void set_run_meta(const std::string& key, const std::string& value) override;
  const SensorLog* recorded_log() const override {
    return !replay_ && opt_.record ? &log_ : nullptr;
  }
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

  /// "runner" (step, echoes, bytes) and "firmware_counters" (AppStatus).
  void add_report(nlohmann::ordered_json& rep, double wall_s) const override;
  std::string progress_note(double) const override { return ""; }
  std::string summary_note(double) const override { return ""; }

 private:
  void boot();
  void end(StopReason why);
  void on_trigger_fall(uint8_t sensor, uint32_t fall_us);
  void apply_world_inputs(uint32_t dt_us);
  void apply_replay_inputs();
  void sample_imu();
  void record_encoders();
  void move_uart(double now_s);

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
  std::function<void(const ImuRecord&)> imu_sink_;
  UartWire wire_;

  uint64_t now_us_ = 0;
  uint32_t encoder_reads_ = 0;
  uint64_t echoes_ = 0;
  uint64_t timeouts_ = 0;
  uint32_t firmware_resets_ = 0;
  StopReason reason_ = StopReason::MaxTime;
  bool over_ = false;
};

}  // namespace hm::sim
