/// @file
/// BridgeCore: everything the bridge does with the firmware's byte stream, with no clock and no
/// I/O of its own (the handymap-bridge program and the simulator runner drive it):
///   bytes in  -> streaming frame decoder -> Hello handshake (refuses another protocol version or
///               schema hash, by name) -> Telemetry (EKF predict) + IMU samples (EKF updates) ->
///               SonarScan (log-odds layer at the fused pose) + GridStrip / GridDelta (counts layer)
///   poll()    -> StripAck for every strip, PoseCorrection at a configured rate, Ping keepalive,
///               Mode, explorer waypoints at the planning rate, HelloRequest while unlinked.
/// A board reset (a new Hello followed by a firmware clock that went back) keeps the map and the
/// fused pose, re-registers the firmware's pose and resends mode and waypoints.
#pragma once
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hm/bridge/fusion/ekf.hpp"
#include "hm/bridge/fusion/imu.hpp"
#include "hm/bridge/mapping/explorer.hpp"
#include "hm/bridge/mapping/export.hpp"
#include "hm/bridge/mapping/global_map.hpp"
#include "hm/proto/frame.hpp"

namespace hm::link {

/// EkfConfig with the wheel heading noise of hobby-grade encoders and chassis (see BridgeConfig::ekf).
/// The wheels' heading noise is set high on purpose: their errors are systematic (base width,
/// wheel sizes), not white, and a filter that half-trusted them would push every turn's scale
/// error into the gyro bias. With these values the gyro carries the heading while moving and the
/// bias is learnt when the robot stands still.
inline fusion::EkfConfig bridge_ekf_defaults() {
  fusion::EkfConfig c;
  c.dtheta_var_per_m = 5e-2;        // rad^2 per m: encoder quantisation, wheel mismatch
  c.dtheta_var_per_rad = 4e-2;      // rad^2 per rad turned: skid, base-width error
  c.gyro_bias_rw_rad2_s3 = 4e-10;   // MPU-9250 class bias wander
  return c;
}

/// Tuning of a BridgeCore. Rates are in the caller's clock (now_s).
struct BridgeConfig {
  std::string explore = "frontier";     ///< "frontier", "dfs" or "none" (firmware wanders alone)
  double pose_correction_hz = 2.0;      ///< PoseCorrection rate; 0 = never send
  double ping_period_s = 0.25;          ///< keepalive (firmware stops after 1 s of silence)
  double hello_request_period_s = 2.0;  ///< HelloRequest while no valid Hello was accepted
  double plan_period_s = 1.0;           ///< explorer step period
  double explore_warmup_s = 2.0;        ///< no planning (nor "done") before this much telemetry
  double stats_log_period_s = 10.0;     ///< link statistics line; 0 = never
  size_t max_waypoints = 8;             ///< points per Waypoints message (halved on an Ack Full)
  mapping::MapConfig map;               ///< global map (resolution should equal Hello::cell_mm)
  /// Filter tuning. The heading noise of the wheels is raised over the filter's defaults for
  /// hobby encoders: at 48 counts per wheel turn one count is about one degree of heading, and a
  /// cheap chassis skids by percents in turns; the gyro then carries the heading.
  fusion::EkfConfig ekf = bridge_ekf_defaults();
  double gyro_var_rad2_s2 = 4e-4;       ///< used when an IMU sample carries no variance
  /// Odometry quantum: heading change of one encoder count on one wheel (rad) and the axle
  /// travel of one count (m). Thesis robot: 2.75 mm per count, 150 mm base.
  double odom_quantum_rad = 0.02;
  double odom_quantum_m = 0.0015;
  /// Gyro rate (rad/s, less the estimated bias) below which an interval without encoder counts
  /// is taken as at rest.
  double still_gyro_rad_s = 0.03;
  /// Sonar mounts by sensor index. Empty: Hello::sonar_count sensors evenly spaced on a ring of
  /// sonar_ring_m, looking outwards (sensor i at i * 360 / count degrees), as the firmware has.
  std::vector<mapping::SonarMount> sonar_mounts;
  double sonar_ring_m = 0.09;
  double sonar_half_angle_rad = 0.2618;  ///< 15 degrees (the firmware's HIMM cone half-angle)
  /// Log sink (one line, no newline). Default: none (the program sets stderr).
  std::function<void(const std::string&)> log;
};

/// Link and processing counters (cumulative; decoder counters include everything since start).
struct LinkStats {
  uint64_t bytes_rx = 0;
  uint64_t bytes_tx = 0;
  uint64_t frames_ok = 0;         ///< valid frames (decoder)
  uint64_t crc_errors = 0;
  uint64_t oversize_frames = 0;
  uint64_t framing_errors = 0;
  uint64_t version_errors = 0;
  uint64_t type_errors = 0;
  uint64_t seq_gaps = 0;
  uint64_t frames_lost = 0;       ///< per the sequence numbers
  uint64_t duplicates = 0;
  uint64_t resyncs = 0;           ///< rejected frames (the decoder resynchronised after each)
  uint64_t decode_errors = 0;     ///< valid frame, payload did not decode
  uint64_t frames_ignored = 0;    ///< frames before a valid handshake, or bridge->firmware types
  uint64_t hellos = 0;
  uint64_t handshake_refusals = 0;
  uint64_t board_resets = 0;
  uint64_t transport_reopens = 0;
  uint64_t telemetry = 0;
  uint64_t sonar_scans = 0;
  uint64_t sonar_readings_used = 0;
  uint64_t grid_deltas = 0;
  uint64_t strips_received = 0;   ///< GridStrip frames, retransmissions included
  uint64_t strips_applied = 0;    ///< distinct strips written to the counts layer
  uint64_t strips_duplicate = 0;  ///< retransmissions of a strip already applied
  uint64_t strips_acked = 0;
  uint64_t strip_seq_gaps = 0;    ///< times the strip sequence skipped ahead
  uint64_t strips_missing = 0;    ///< skipped strip numbers never received (so far)
  uint64_t strips_dropped_by_firmware = 0;  ///< StripDropped events
  uint64_t pose_corrections_sent = 0;
  uint64_t pose_corrections_applied = 0;    ///< Acked Ok by the firmware
  uint64_t pose_corrections_rejected = 0;   ///< Acked with another status (snapshot expired)
  uint64_t commands_rejected = 0;           ///< other commands Acked with a failure
  uint64_t pings_sent = 0;
  uint64_t pongs = 0;
  double last_rtt_s = 0.0;                  ///< Ping -> Pong round trip
  uint64_t plans = 0;
  uint64_t waypoint_messages = 0;
  uint64_t imu_samples = 0;
  uint64_t gyro_gated_intervals = 0;  ///< odometry intervals whose gyro mean failed the gate
  uint64_t firmware_status_logs = 0;
};

/// One point of the trajectory: the firmware's own odometry and the fused estimate.
struct TrajectoryPoint {
  double time_s = 0.0;      ///< caller clock (EKF time)
  uint32_t fw_time_ms = 0;  ///< firmware clock
  mapping::Pose2 firmware;  ///< firmware's pose (its frame = the map frame)
  mapping::Pose2 fused;     ///< EKF pose after this telemetry and the IMU samples before it
};

/// The bridge's protocol engine, fusion and mapping. Not thread-safe.
class BridgeCore {
 public:
  /// Builds the core. imu (optional, may be null, not owned, must outlive the core): source of IMU
  /// samples stamped in the caller's clock (now_s). Throws std::invalid_argument for an unknown
  /// cfg.explore.
  explicit BridgeCore(BridgeConfig cfg, fusion::ImuSource* imu = nullptr);
  ~BridgeCore();
  BridgeCore(const BridgeCore&) = delete;
  BridgeCore& operator=(const BridgeCore&) = delete;

  /// Feeds n bytes received from the firmware at now_s (s, caller's monotonic clock). Replies
  /// (StripAck) are queued for the next poll().
  void on_bytes(const uint8_t* data, size_t n, double now_s);
  /// Runs the periodic work due at now_s and appends every byte to send to tx_out.
  void poll(double now_s, std::vector<uint8_t>& tx_out);
  /// Tells the core the transport was (re)opened: partial frames are dropped, the sequence
  /// expectation forgotten and a HelloRequest sent (the map and the pose are kept).
  void on_transport_reopened(double now_s);
  /// Replaces the IMU source (null = none).
  void set_imu_source(fusion::ImuSource* imu) { imu_ = imu; }

  /// True after a matching Hello (until a mismatching one).
  bool linked() const { return linked_; }
  /// Why the last Hello was refused ("" when none was), e.g.
  /// "firmware refused: schema hash 0x12345678 differs from the bridge's 0x9abcdef0".
  const std::string& handshake_error() const { return handshake_error_; }
  /// The last accepted Hello (zeroes before the first).
  const proto::Hello& hello() const { return hello_; }
  /// True once the explorer found nothing left to explore; reason says why.
  bool exploration_done() const { return done_; }
  const std::string& exploration_reason() const { return done_reason_; }
  /// Current fused pose (map frame = the firmware's initial frame).
  mapping::Pose2 fused_pose() const;
  /// The filter (for its counters and covariance).
  const fusion::Ekf& ekf() const { return ekf_; }
  /// Trajectory since start: one point per Telemetry after at least 1 cm or 1 degree of fused
  /// motion (a robot at rest adds none, so memory stays flat when the map stops growing).
  const std::vector<TrajectoryPoint>& trajectory() const { return trajectory_; }
  /// Distance along the fused trajectory, m.
  double distance_m() const { return distance_m_; }
  const LinkStats& stats() const { return stats_; }
  const mapping::GlobalMap& map() const { return map_; }
  /// The explorer (null for explore "none").
  const mapping::Explorer* explorer() const { return explorer_.get(); }
  /// The waypoints last sent to the firmware (map frame, m; empty = none).
  const std::vector<mapping::Point2>& planned_path() const { return waypoints_; }
  /// One-line summary of stats() for the log.
  std::string stats_line() const;
  /// Link statistics, handshake, exploration and EKF figures as JSON (the report's "bridge" part).
  nlohmann::ordered_json report_json() const;
  /// Writes map.pgm, map.yaml, map.png (fused trajectory red, firmware odometry orange, plus
  /// extra_trajectories), counts.pgm, cells.csv and report.json (report_json() merged with
  /// extra_report's keys, which win) into dir, creating it. Returns the first failure.
  mapping::IoResult export_to(const std::string& dir,
                              const std::vector<mapping::Trajectory>& extra_trajectories = {},
                              const nlohmann::ordered_json& extra_report = nlohmann::ordered_json::object()) const;

 private:
  struct PoseRecord {
    uint32_t fw_time_ms;
    mapping::Pose2 fw;
    mapping::Pose2 fused;
  };
  struct PendingCorrection {
    uint8_t seq;
    double dx_m, dy_m, dtheta_rad;
  };

  void log(const std::string& line) const;
  void on_frame(const proto::Frame& f, double now_s);
  void on_hello(const proto::Hello& h, uint8_t seq, double now_s);
  void on_telemetry(const proto::Telemetry& t, double now_s);
  void on_scan(const proto::SonarScan& s);
  void on_strip(const proto::GridStrip& s);
  void on_delta(const proto::GridDelta& d);
  void on_ack(const proto::Ack& a);
  void board_reset(double now_s);
  void sync_decoder_stats();
  /// Gyro samples of one odometry interval.
  struct GyroWindow {
    uint32_t n = 0;
    double mean_rad_s = 0.0;
    double var_mean_rad2_s2 = 0.0;  ///< variance of the mean
  };
  /// Takes the queued IMU samples up to t_s (s, the filter's clock) and integrates the gyro over
  /// (filter time, t_s]; integrate = false only drops them (before the filter starts).
  GyroWindow take_gyro_until(double t_s, bool integrate);
  mapping::Pose2 fused_at(uint32_t fw_time_ms, const mapping::Pose2& fw_pose) const;
  void plan(double now_s);
  void send_mode(uint8_t mode);
  void send_waypoints();
  template <typename M>
  uint8_t send(const M& m);

  BridgeConfig cfg_;
  fusion::ImuSource* imu_;
  mapping::GlobalMap map_;
  std::unique_ptr<mapping::Explorer> explorer_;
  fusion::Ekf ekf_;
  proto::FrameDecoder<proto::kDefaultDecoderBytes, uint32_t> decoder_;
  proto::FrameEncoder encoder_;
  std::vector<uint8_t> tx_;
  LinkStats stats_;

  // handshake
  bool linked_ = false;
  bool ever_linked_ = false;
  bool reregister_ = false;
  std::string handshake_error_;
  proto::Hello hello_{};
  double next_hello_request_s_ = 0.0;

  // odometry / fusion
  bool ekf_started_ = false;
  bool have_baseline_ = false;
  mapping::Pose2 fw_baseline_;      ///< firmware pose at the last predict (corrections applied)
  uint32_t last_fw_time_ms_ = 0;
  bool have_clock_ = false;
  double clock_offset_s_ = 0.0;     ///< caller time - firmware time
  double first_telemetry_s_ = -1.0;
  bool have_imu_pending_ = false;
  fusion::ImuSample imu_pending_;
  bool have_gyro_prev_ = false;  ///< gyro_prev_ holds the last IMU sample integrated
  fusion::ImuSample gyro_prev_;
  std::deque<PoseRecord> records_;
  std::vector<mapping::SonarMount> mounts_;
  std::vector<TrajectoryPoint> trajectory_;
  double distance_m_ = 0.0;
  std::deque<PendingCorrection> corrections_;
  double next_correction_s_ = 0.0;

  // strips (extended sequence numbers of the current firmware boot)
  bool have_strip_seq_ = false;
  int64_t strip_high_ = 0;
  std::set<int64_t> strips_seen_;
  std::set<int64_t> strips_missing_;
  uint64_t strips_missing_pruned_ = 0;

  // commands
  uint8_t mode_ = 0;
  bool mode_sent_ = false;
  bool snapshot_requested_ = false;
  std::vector<mapping::Point2> waypoints_;
  // [explore] the explorer's final heading for a single waypoint (sent as a Goal with heading)
  bool goal_has_heading_ = false;
  double goal_heading_rad_ = 0.0;
  double next_plan_s_ = 0.0;
  bool done_ = false;
  std::string done_reason_;
  double next_ping_s_ = 0.0;
  uint32_t ping_token_ = 0;
  double ping_sent_s_ = 0.0;
  double next_stats_s_ = 0.0;
  double last_now_s_ = 0.0;
};

/// Text of the refusal for a Hello whose protocol_version / schema_hash do not match this build
/// ("" when they match): "firmware refused: protocol version F differs from the bridge's B" or
/// "firmware refused: schema hash 0xF differs from the bridge's 0xB" (8 hex digits).
std::string handshake_refusal(uint16_t protocol_version, uint32_t schema_hash);

}  // namespace hm::link
