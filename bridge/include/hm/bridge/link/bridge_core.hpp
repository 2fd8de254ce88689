/// @file
/// BridgeCore: the bridge's small facade over its parts, with no clock and no I/O of its own (the
/// handymap-bridge program and the simulator runner drive it; files are written by
/// export_bridge(), bridge_export.hpp):
///   LinkSession        framing, handshake and refusal, ping, transmit queue (link_session.hpp)
///   StripTracker       strip sequence numbers, duplicates, the missing set (strip_tracker.hpp)
///   wire               firmware messages to mapping types (wire.hpp)
///   OdometryFusion     the EKF driven by odometry and gyro (fusion/odometry_fusion.hpp)
///   ScanRegistration   pose history, sonar readings into the map (mapping/scan_registration.hpp)
///   MapCorrection      pseudo-scans matched against the map, keyframes, loop closure
///                      (slam/map_correction.hpp)
///   PoseCorrections    the pose-correction protocol (pose_corrections.hpp)
///   ExplorationControl plan timing, waypoints, done (mapping/exploration_control.hpp)
///   LinkStats          the counters and their one table (link_stats.hpp)
/// A board reset (a new Hello followed by a firmware clock that went back) keeps the map and the
/// fused pose, re-registers the firmware's pose and resends mode and waypoints.
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hm/bridge/fusion/imu.hpp"
#include "hm/bridge/fusion/odometry_fusion.hpp"
#include "hm/bridge/link/link_session.hpp"
#include "hm/bridge/link/link_stats.hpp"
#include "hm/bridge/link/pose_corrections.hpp"
#include "hm/bridge/link/strip_tracker.hpp"
#include "hm/bridge/link/window_mirror.hpp"
#include "hm/bridge/mapping/exploration_control.hpp"
#include "hm/bridge/mapping/export.hpp"
#include "hm/bridge/mapping/global_map.hpp"
#include "hm/bridge/mapping/scan_registration.hpp"
#include "hm/bridge/slam/map_correction.hpp"

namespace hm::link {

using fusion::bridge_ekf_defaults;

/// Tuning of a BridgeCore. Rates are in the caller's clock (now_s).
struct BridgeConfig {
  std::string explore = "frontier";     ///< "frontier", "dfs" or "none" (firmware wanders alone)
  double pose_correction_hz = 2.0;      ///< PoseCorrection rate; 0 = never send
  double ping_period_s = 0.25;          ///< keepalive (firmware stops after 1 s of silence)
  double hello_request_period_s = 2.0;  ///< HelloRequest while no valid Hello was accepted
  double plan_period_s = 1.0;           ///< explorer step period
  double command_retry_s = 0.5;      ///< a Mode, Goal or Waypoints not Acked by then is sent again
  double explore_warmup_s = 2.0;     ///< no planning (nor "done") before this much telemetry
  double stats_log_period_s = 10.0;  ///< link statistics line; 0 = never
  size_t max_waypoints = 8;          ///< points per Waypoints message (halved on an Ack Full)
  mapping::MapConfig map;            ///< global map (resolution should equal Hello::cell_mm)
  /// Filter tuning (fusion/odometry_fusion.hpp: the wheels' heading noise is raised for hobby
  /// encoders, so the gyro carries the heading).
  fusion::EkfConfig ekf = bridge_ekf_defaults();
  double gyro_var_rad2_s2 = 4e-4;  ///< used when an IMU sample carries no variance
  double odom_quantum_rad = 0.02;  ///< heading change of one encoder count (rad)
  double odom_quantum_m = 0.0015;  ///< axle travel of one encoder count (m)
  /// Rest stops: while the robot explores, it is stopped for a rest (a zero-velocity update that
  /// learns the gyro bias again) once the heading error the bias's uncertainty has built up since
  /// the last rest exceeds rest_heading_budget_rad (< 0, the default: the angle of half a map cell
  /// at the sonar's maximum range, map.resolution_m / 2 / map.sonar.max_range_m, 0.36 deg for
  /// 50 mm and 4 m; 0 = never stop). A stop lasts until rest_hold_intervals odometry intervals
  /// were fused as at rest, rest_hold_max_s at most; one that timed out waits rest_retry_s.
  double rest_heading_budget_rad = -1.0;
  uint32_t rest_hold_intervals = 10;
  double rest_hold_max_s = 3.0;
  double rest_retry_s = 15.0;
  /// Sonar mounts by sensor index, overriding the firmware's SonarMounts message (empty: use the
  /// firmware's; readings are not mapped until it arrives).
  std::vector<mapping::SonarMount> sonar_mounts;
  double sonar_half_angle_rad = 0.2618;  ///< cone half-angle of every sonar (HC-SR04: 15 deg)
  /// Map-based correction and loop closure (slam.enabled false: readings go straight into the map
  /// at the fused pose, as before issue 13).
  slam::SlamConfig slam;
  /// Keep every reading and re-render the map at the run's end with its walls known
  /// (refine_map()).
  bool refine_map = true;
  /// Log sink (one line, no newline). Default: none (the program sets stderr).
  std::function<void(const std::string&)> log;
};

/// One point of the trajectory: the firmware's own odometry and the fused estimate.
struct TrajectoryPoint {
  double time_s = 0.0;      ///< caller clock (EKF time)
  uint32_t fw_time_ms = 0;  ///< firmware clock
  mapping::Pose2 firmware;  ///< firmware's pose (its frame = the map frame)
  mapping::Pose2 fused;     ///< EKF pose after this telemetry and the IMU samples before it
};

/// The bridge's protocol engine, fusion and mapping. Not thread-safe.
class BridgeCore final : private LinkHandler {
 public:
  /// Builds the core. imu (optional, may be null, not owned, must outlive the core): source of IMU
  /// samples stamped in the caller's clock (now_s). Throws std::invalid_argument for an unknown
  /// cfg.explore.
  explicit BridgeCore(BridgeConfig cfg, fusion::ImuSource* imu = nullptr);
  ~BridgeCore() override;
  BridgeCore(const BridgeCore&) = delete;
  BridgeCore& operator=(const BridgeCore&) = delete;

  /// Feeds n bytes received from the firmware at now_s (s, caller's monotonic clock). Replies
  /// (StripAck) are queued for the next poll().
  void on_bytes(const uint8_t* data, size_t n, double now_s);
  /// Runs the periodic work due at now_s and appends every byte to send to tx_out.
  void poll(double now_s, std::vector<uint8_t>& tx_out);
  /// Tells the core the transport was (re)opened: partial frames are dropped, the sequence
  /// expectation forgotten and a HelloRequest sent (the map and the pose are kept).
  void on_transport_reopened(double now_s) { session_.on_transport_reopened(now_s); }
  /// Replaces the IMU source (null = none).
  void set_imu_source(fusion::ImuSource* imu) { imu_ = imu; }

  /// True after a matching Hello (until a mismatching one).
  bool linked() const { return session_.linked(); }
  /// Why the last Hello was refused ("" when none was), e.g.
  /// "firmware refused: schema hash 0x12345678 differs from the bridge's 0x9abcdef0".
  const std::string& handshake_error() const { return session_.handshake_error(); }
  /// The last accepted Hello (zeroes before the first).
  const proto::Hello& hello() const { return session_.hello(); }
  /// True once the explorer found nothing left to explore; reason says why.
  bool exploration_done() const { return exploration_.done(); }
  const std::string& exploration_reason() const { return exploration_.reason(); }
  /// Current fused pose (map frame = the firmware's initial frame).
  mapping::Pose2 fused_pose() const { return fusion_.pose(); }
  /// The time fused_pose() refers to (the last Telemetry's pose time, caller clock, s; 0 before).
  double fused_time_s() const { return fusion_.time_s(); }
  /// The filter (for its counters and covariance).
  const fusion::Ekf& ekf() const { return fusion_.ekf(); }
  /// Trajectory since start: one point per Telemetry after at least 1 cm or 1 degree of fused
  /// motion (a robot at rest adds none, so memory stays flat when the map stops growing).
  const std::vector<TrajectoryPoint>& trajectory() const { return trajectory_; }
  /// Distance along the fused trajectory, m.
  double distance_m() const { return distance_m_; }
  /// Counters of every part (a snapshot, valid until the next call).
  const LinkStats& stats() const;
  const mapping::GlobalMap& map() const { return map_; }
  /// The firmware's HIMM window from GridDeltas alone (window_mirror.hpp).
  const WindowMirror& window() const { return window_; }
  /// The run is over: re-renders the map's log-odds layer from every reading with the walls
  /// mapped by now known from the start (GlobalMap::rerender_knowing_walls; a no-op unless
  /// BridgeConfig::refine_map). Call once, before scoring and exporting the map.
  void refine_map();
  /// The map-based correction (its counters, keyframes and graph).
  const slam::MapCorrection& map_correction() const { return slam_; }
  /// The explorer (null for explore "none").
  const mapping::Explorer* explorer() const { return exploration_.explorer(); }
  /// The waypoints last sent to the firmware (map frame, m; empty = none).
  const std::vector<mapping::Point2>& planned_path() const { return exploration_.waypoints(); }
  /// One-line summary of stats() for the log.
  std::string stats_line() const;
  /// Link statistics, handshake, exploration, firmware health and EKF figures as JSON (the
  /// report's "bridge" part). "firmware_health": resets (board resets seen), status_logs,
  /// loop_overruns (summed over boots), worst_tick_us (longest control tick reported),
  /// min_free_stack_bytes (lowest painted-stack reserve reported; null before the first
  /// StatusLog), and the last Hello's reset_cause_flags and last_assert_id.
  nlohmann::ordered_json report_json() const;
  /// Writes the run's files into dir (export_bridge(); this facade's one I/O call, kept for its
  /// callers). Returns the first failure.
  mapping::IoResult export_to(
      const std::string& dir, const std::vector<mapping::Trajectory>& extra_trajectories = {},
      const nlohmann::ordered_json& extra_report = nlohmann::ordered_json::object()) const;

 private:
  // LinkHandler
  void on_hello(const proto::Hello& h, double now_s) override;
  void on_telemetry(const proto::Telemetry& t, double now_s) override;
  void on_scan(const proto::SonarScan& s) override;
  void on_strip(const proto::GridStrip& s) override;
  void on_delta(const proto::GridDelta& d) override;
  void on_ack(const proto::Ack& a) override;
  void on_status_log(const proto::StatusLog& s) override;
  void on_sonar_mounts(const proto::SonarMounts& m) override;
  void on_pong(uint32_t fw_time_ms, double sent_s, double now_s) override;

  void log(const std::string& line) const;
  void board_reset();
  /// Moves the IMU source's samples up to t_s (and the first one after it) into the fusion.
  void pump_imu(double t_s);
  void record_trajectory(const proto::Telemetry& t, double t_s, const mapping::Pose2& fw,
                         const mapping::Pose2& fused);
  void plan(double now_s);
  void send_mode(uint8_t mode);
  void send_waypoints();
  void resend_unacked(double now_s);

  /// A command the firmware Acks, sent and not Acked yet (sent_s < 0: stamped at the next poll).
  struct PendingCommand {
    bool pending = false;
    uint8_t type = 0;
    uint8_t seq = 0;
    double sent_s = -1.0;
  };

  /// Counters the facade itself keeps (the parts keep theirs).
  struct Counters {
    uint64_t board_resets = 0;
    uint64_t telemetry = 0;
    uint64_t sonar_scans = 0;
    uint64_t sonar_readings_used = 0;
    uint64_t grid_deltas = 0;
    uint64_t strips_received = 0;
    uint64_t strips_deferred = 0;
    uint64_t boots_continuing_strips = 0;
    uint64_t boots_restarting_strips = 0;
    uint64_t strips_applied = 0;
    uint64_t strips_acked = 0;
    uint64_t strips_dropped_by_firmware = 0;
    uint64_t commands_rejected = 0;
    uint64_t commands_resent = 0;
    uint64_t waypoint_messages = 0;
    uint64_t firmware_status_logs = 0;
    uint64_t scans_without_mounts = 0;
    uint64_t rest_holds = 0;
    uint64_t readings_repeated_at_rest = 0;  ///< not mapped: repeats during a rest stop
  };
  /// A rest stop in progress (see BridgeConfig::rest_heading_budget_rad).
  struct RestHold {
    bool active = false;
    uint8_t resume_mode = 0;      ///< the mode to send back when it ends
    uint64_t rest_start = 0;      ///< fusion_.rest_intervals() when it began
    uint64_t rest_target = 0;     ///< fusion_.rest_intervals() that ends it
    uint32_t sensors_mapped = 0;  ///< sensors (bit = index) mapped since the robot stood still
    double until_s = 0.0;         ///< it ends by then in any case
    double next_allowed_s = 0.0;  ///< no new stop before (after one that timed out)
  };
  /// Starts or ends a rest stop at now_s; returns true while one is in progress.
  bool rest_hold(double now_s);
  /// During a rest stop, once the robot stands still: drops from readings every sensor's reading
  /// after its first (counted). Returns false when none is left to map.
  bool keep_first_at_rest(std::vector<mapping::RangeReading>& readings);
  /// What the firmware's StatusLogs said about its health.
  struct FirmwareHealth {
    uint64_t loop_overruns = 0;         ///< summed over boots
    uint16_t last_overruns = 0;         ///< the last StatusLog's counter (wraps at 65536)
    uint16_t worst_tick_us = 0;         ///< longest control tick reported
    uint16_t min_free_stack_bytes = 0;  ///< lowest reported (valid when reported)
    bool reported = false;              ///< a StatusLog arrived
  };

  BridgeConfig cfg_;
  fusion::ImuSource* imu_;
  mapping::GlobalMap map_;
  LinkSession session_;
  fusion::OdometryFusion fusion_;
  mapping::ScanRegistration registration_;
  slam::MapCorrection slam_;
  StripTracker strips_;
  WindowMirror window_;  ///< the firmware's window from GridDeltas alone (window.pgm)
  PoseCorrections corrections_;
  mapping::ExplorationControl exploration_;
  Counters counters_;
  FirmwareHealth health_;
  mutable LinkStats stats_;
  std::vector<TrajectoryPoint> trajectory_;
  double distance_m_ = 0.0;
  uint8_t mode_ = 0;
  bool mode_sent_ = false;
  bool snapshot_requested_ = false;
  bool have_mounts_ = false;
  bool strips_await_hello_ = false;  ///< a board reset seen, its Hello (strip numbering) not yet
  bool have_strip_epoch_ = false;
  uint8_t strip_epoch_ = 0;  ///< Hello::strip_epoch of the numbering strips_ holds
  RestHold hold_;
  PendingCommand mode_cmd_;  ///< the last Mode
  PendingCommand path_cmd_;  ///< the last Goal or Waypoints
  double next_stats_s_ = 0.0;
  double last_now_s_ = 0.0;  ///< time of the bytes being handled
};

}  // namespace hm::link
