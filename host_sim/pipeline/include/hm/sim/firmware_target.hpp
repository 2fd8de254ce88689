// What the run pipeline drives: a firmware target (the native app in lockstep, sim::Runner, or the
// AVR image in simavr, avrsim::AvrMission) stepped on one simulated clock, its UART connected to a
// LinkPeer. The pipeline owns the loop, the trajectory, the report and the export; a target owns
// only its firmware, its plant and its wire.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hm/sim/plant.hpp"
#include "hm/sim/sensor_log.hpp"

namespace hm::sim {

/// Something the firmware's UART talks to. Both calls happen once per step.
class LinkPeer {
 public:
  virtual ~LinkPeer() = default;
  /// Bytes the firmware sent during the step ending at now_s (s of simulated time).
  virtual void from_firmware(const uint8_t* data, size_t n, double now_s) = 0;
  /// Appends bytes the peer wants to send to the firmware at now_s.
  virtual void to_firmware(double now_s, std::vector<uint8_t>& out) = 0;
};

/// Why a run ended.
enum class StopReason {
  MaxTime,
  Done,
  ReplayEnd,
  Interrupted,
  Watchdog,
  ReplayDiverged,
  CpuStopped
};
/// "max-sim-s", "done", "replay-end", "interrupted", "watchdog", "replay-diverged", "cpu-stopped".
const char* stop_reason_name(StopReason r);
/// True for the reasons that mean the run failed (watchdog, replay divergence, CPU stopped).
bool stop_is_failure(StopReason r);

/// One trajectory sample: true pose (map frame = the firmware's start frame; world frame too),
/// the estimate from the link peer (fused) and the firmware's own odometry.
struct TrajectorySample {
  double t_s = 0.0;
  Pose2 true_map;
  Pose2 true_world;
  Pose2 estimate;
  bool has_estimate = false;
  double estimate_stamp_s = -1.0;  ///< simulated time the estimate is of (-1: unknown)
  Pose2 firmware;
};

/// A firmware and its plant, advanced one step at a time by the run loop.
class FirmwareTarget {
 public:
  virtual ~FirmwareTarget() = default;

  /// Advances one step of simulated time (firmware, plant, UART exchange with the peer). Returns
  /// false when the target itself ended the run (see stop_reason()); then it does nothing more.
  virtual bool step() = 0;
  /// Ends the run for a reason the loop decided (Done, Interrupted, MaxTime); the target records
  /// the end in its log. No effect once the run is over.
  virtual void finish(StopReason why) = 0;
  /// Why the run ended (meaningful once step() returned false or finish() was called).
  virtual StopReason stop_reason() const = 0;
  /// For a failing stop: what happened, one sentence without the program name ("" otherwise;
  /// the pipeline words the watchdog itself).
  virtual std::string stop_detail() const = 0;

  /// Simulated time since boot, us / s.
  virtual uint64_t now_us() const = 0;
  double now_s() const { return static_cast<double>(now_us()) * 1e-6; }
  /// The simulated robot; null when the run has none (a replay).
  virtual const SimRobot* robot() const = 0;
  /// The firmware's map frame (origin = the start pose in the world).
  virtual const MapFrame& frame() const = 0;
  /// The firmware's own pose (its odometry), map frame.
  virtual Pose2 firmware_pose() const = 0;

  /// Connects the firmware UART to @p peer (not owned; null = nothing listens).
  virtual void set_peer(LinkPeer* peer) = 0;
  /// IMU sample sink, called at the IMU's rates (none when the robot has no IMU).
  virtual void set_imu_sink(std::function<void(const ImuRecord&)> f) = 0;
  /// Records key = value in the header of the inputs log (sensors.csv); no effect on a target that
  /// records nothing or replays.
  virtual void set_run_meta(const std::string& key, const std::string& value) = 0;
  /// The inputs recorded so far, to be written as sensors.csv; null when the target records none.
  virtual const SensorLog* recorded_log() const = 0;

  /// The firmware's HIMM window as its own RAM holds it: origin (global cells) and size into the
  /// references. False (nothing written) when the target cannot read the firmware's memory.
  virtual bool firmware_window(int16_t& origin_x_cells, int16_t& origin_y_cells, uint8_t& w_cells,
                               uint8_t& h_cells) const {
    (void)origin_x_cells;
    (void)origin_y_cells;
    (void)w_cells;
    (void)h_cells;
    return false;
  }
  /// HIMM code (hm/core/himm.hpp) of global cell (x_cells, y_cells) in that RAM (0 outside).
  virtual uint8_t firmware_window_code(int16_t x_cells, int16_t y_cells) const {
    (void)x_cells;
    (void)y_cells;
    return 0;
  }

  /// Adds the target's own report keys (firmware counters, emulator figures) to @p rep; @p wall_s
  /// is the run's wall-clock time, s.
  virtual void add_report(nlohmann::ordered_json& rep, double wall_s) const = 0;
  /// Text appended to the progress line after the common figures ("" for none), e.g.
  /// ", 16.0 MHz emulated"; @p wall_s: wall-clock time so far, s.
  virtual std::string progress_note(double wall_s) const = 0;
  /// Text appended to the final speed-up line ("" for none).
  virtual std::string summary_note(double wall_s) const = 0;
};

}  // namespace hm::sim
