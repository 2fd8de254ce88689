/// @file
/// LinkStats: the bridge's link and processing counters in one snapshot, and the one table that
/// names them: report.json's "link" object and the periodic log line are both produced from it.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hm::link {

/// Link and processing counters (cumulative; decoder counters include everything since start).
struct LinkStats {
  uint64_t bytes_rx = 0;
  uint64_t bytes_tx = 0;
  uint64_t frames_ok = 0;  ///< valid frames (decoder)
  uint64_t crc_errors = 0;
  uint64_t oversize_frames = 0;
  uint64_t framing_errors = 0;
  uint64_t version_errors = 0;
  uint64_t type_errors = 0;
  uint64_t seq_gaps = 0;
  uint64_t frames_lost = 0;  ///< per the sequence numbers
  uint64_t duplicates = 0;
  uint64_t resyncs = 0;         ///< rejected frames (the decoder resynchronised after each)
  uint64_t decode_errors = 0;   ///< valid frame, payload did not decode
  uint64_t frames_ignored = 0;  ///< frames before a valid handshake, or bridge->firmware types
  uint64_t hellos = 0;
  uint64_t handshake_refusals = 0;
  uint64_t board_resets = 0;
  uint64_t transport_reopens = 0;
  uint64_t telemetry = 0;
  uint64_t sonar_scans = 0;
  uint64_t sonar_readings_used = 0;
  uint64_t scans_without_mounts = 0;  ///< SonarScans dropped before the SonarMounts arrived
  uint64_t grid_deltas = 0;
  uint64_t strips_received = 0;  ///< GridStrip frames, retransmissions included
  uint64_t strips_deferred = 0;  ///< received after a board reset, before its Hello (not acked)
  uint64_t boots_continuing_strips = 0;  ///< new boots that kept their unacked strips
  /// New boots that numbered their strips from 0: after a power loss the strips the old boot had
  /// not got acked are lost (a watchdog reset keeps them).
  uint64_t boots_restarting_strips = 0;
  uint64_t strips_applied = 0;    ///< distinct strips written to the counts layer
  uint64_t strips_duplicate = 0;  ///< retransmissions of a strip already applied
  uint64_t strips_acked = 0;
  uint64_t strip_seq_gaps = 0;              ///< times the strip sequence skipped ahead
  uint64_t strips_missing = 0;              ///< skipped strip numbers never received (so far)
  uint64_t strips_dropped_by_firmware = 0;  ///< StripDropped events
  uint64_t pose_corrections_sent = 0;
  uint64_t pose_corrections_applied = 0;   ///< Acked Ok by the firmware
  uint64_t pose_corrections_rejected = 0;  ///< Acked with another status (snapshot expired)
  uint64_t commands_rejected = 0;          ///< other commands Acked with a failure
  uint64_t commands_resent = 0;  ///< Mode / Goal / Waypoints sent again for want of an Ack
  uint64_t pings_sent = 0;
  uint64_t pongs = 0;
  double last_rtt_s = 0.0;  ///< Ping -> Pong round trip
  uint64_t plans = 0;
  uint64_t waypoint_messages = 0;
  uint64_t imu_samples = 0;
  uint64_t gyro_gated_intervals = 0;       ///< odometry intervals whose gyro mean failed the gate
  uint64_t rest_intervals = 0;             ///< odometry intervals fused as at rest (bias learnt)
  uint64_t rest_holds = 0;                 ///< stops the bridge made for a rest (BridgeConfig)
  uint64_t bias_resets = 0;                ///< gyro bias started over (rests kept rejecting it)
  uint64_t readings_repeated_at_rest = 0;  ///< sonar readings not mapped: repeats at a rest stop
  uint64_t firmware_status_logs = 0;
};

/// One row of the table: the report key, the counter (or the one real value, printed in the log
/// line times log_scale), and its label and unit in the log line (label nullptr: not in the line).
struct LinkStatField {
  const char* key;
  uint64_t LinkStats::*count;  ///< nullptr for the real-valued row
  double LinkStats::*value;    ///< nullptr for counter rows
  const char* log_label;
  const char* log_unit;  ///< "" for none
  double log_scale;      ///< real-valued rows only
};

/// Every LinkStats member, in report order.
const std::vector<LinkStatField>& link_stat_fields();

/// report.json's "link" object: every row of the table, in order.
nlohmann::ordered_json link_stats_json(const LinkStats& s);

/// "rx 120 B, tx 44 B, frames 10, ..." : the rows with a log label, in order (the round trip in
/// ms).
std::string link_stats_line(const LinkStats& s);

}  // namespace hm::link
