/// @file
/// The counters' table (link_stats.hpp).
#include "hm/bridge/link/link_stats.hpp"

#include <cstdio>

namespace hm::link {

const std::vector<LinkStatField>& link_stat_fields() {
  using S = LinkStats;
  static const std::vector<LinkStatField> kFields = {
      {"bytes_rx", &S::bytes_rx, nullptr, "rx", "B", 1.0},
      {"bytes_tx", &S::bytes_tx, nullptr, "tx", "B", 1.0},
      {"frames_ok", &S::frames_ok, nullptr, "frames", "", 1.0},
      {"crc_errors", &S::crc_errors, nullptr, "crc", "", 1.0},
      {"oversize_frames", &S::oversize_frames, nullptr, nullptr, "", 1.0},
      {"framing_errors", &S::framing_errors, nullptr, nullptr, "", 1.0},
      {"version_errors", &S::version_errors, nullptr, nullptr, "", 1.0},
      {"type_errors", &S::type_errors, nullptr, nullptr, "", 1.0},
      {"seq_gaps", &S::seq_gaps, nullptr, "gaps", "", 1.0},
      {"frames_lost", &S::frames_lost, nullptr, "lost", "", 1.0},
      {"duplicates", &S::duplicates, nullptr, nullptr, "", 1.0},
      {"resyncs", &S::resyncs, nullptr, "resyncs", "", 1.0},
      {"decode_errors", &S::decode_errors, nullptr, nullptr, "", 1.0},
      {"frames_ignored", &S::frames_ignored, nullptr, nullptr, "", 1.0},
      {"hellos", &S::hellos, nullptr, nullptr, "", 1.0},
      {"handshake_refusals", &S::handshake_refusals, nullptr, nullptr, "", 1.0},
      {"board_resets", &S::board_resets, nullptr, "resets", "", 1.0},
      {"transport_reopens", &S::transport_reopens, nullptr, nullptr, "", 1.0},
      {"telemetry", &S::telemetry, nullptr, nullptr, "", 1.0},
      {"sonar_scans", &S::sonar_scans, nullptr, nullptr, "", 1.0},
      {"sonar_readings_used", &S::sonar_readings_used, nullptr, nullptr, "", 1.0},
      {"scans_without_mounts", &S::scans_without_mounts, nullptr, nullptr, "", 1.0},
      {"grid_deltas", &S::grid_deltas, nullptr, nullptr, "", 1.0},
      {"strips_received", &S::strips_received, nullptr, nullptr, "", 1.0},
      {"strips_deferred", &S::strips_deferred, nullptr, nullptr, "", 1.0},
      {"boots_continuing_strips", &S::boots_continuing_strips, nullptr, nullptr, "", 1.0},
      {"boots_restarting_strips", &S::boots_restarting_strips, nullptr, nullptr, "", 1.0},
      {"strips_applied", &S::strips_applied, nullptr, "strips applied", "", 1.0},
      {"strips_duplicate", &S::strips_duplicate, nullptr, "strips dup", "", 1.0},
      {"strips_acked", &S::strips_acked, nullptr, nullptr, "", 1.0},
      {"strip_seq_gaps", &S::strip_seq_gaps, nullptr, nullptr, "", 1.0},
      {"strips_missing", &S::strips_missing, nullptr, "strips missing", "", 1.0},
      {"strips_dropped_by_firmware", &S::strips_dropped_by_firmware, nullptr, nullptr, "", 1.0},
      {"pose_corrections_sent", &S::pose_corrections_sent, nullptr, nullptr, "", 1.0},
      {"pose_corrections_applied", &S::pose_corrections_applied, nullptr, nullptr, "", 1.0},
      {"pose_corrections_rejected", &S::pose_corrections_rejected, nullptr, nullptr, "", 1.0},
      {"commands_rejected", &S::commands_rejected, nullptr, nullptr, "", 1.0},
      {"commands_resent", &S::commands_resent, nullptr, nullptr, "", 1.0},
      {"pings_sent", &S::pings_sent, nullptr, nullptr, "", 1.0},
      {"pongs", &S::pongs, nullptr, nullptr, "", 1.0},
      {"last_rtt_s", nullptr, &S::last_rtt_s, "rtt", "ms", 1000.0},
      {"plans", &S::plans, nullptr, nullptr, "", 1.0},
      {"waypoint_messages", &S::waypoint_messages, nullptr, nullptr, "", 1.0},
      {"imu_samples", &S::imu_samples, nullptr, nullptr, "", 1.0},
      {"gyro_gated_intervals", &S::gyro_gated_intervals, nullptr, nullptr, "", 1.0},
      {"rest_intervals", &S::rest_intervals, nullptr, nullptr, "", 1.0},
      {"rest_holds", &S::rest_holds, nullptr, nullptr, "", 1.0},
      {"bias_resets", &S::bias_resets, nullptr, nullptr, "", 1.0},
      {"readings_repeated_at_rest", &S::readings_repeated_at_rest, nullptr, nullptr, "", 1.0},
      {"firmware_status_logs", &S::firmware_status_logs, nullptr, nullptr, "", 1.0},
  };
  return kFields;
}

nlohmann::ordered_json link_stats_json(const LinkStats& s) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const LinkStatField& f : link_stat_fields()) {
    if (f.count != nullptr) {
      j[f.key] = s.*(f.count);
    } else {
      j[f.key] = s.*(f.value);
    }
  }
  return j;
}

std::string link_stats_line(const LinkStats& s) {
  std::string out;
  char buf[96];
  for (const LinkStatField& f : link_stat_fields()) {
    if (f.log_label == nullptr) continue;
    if (f.count != nullptr) {
      std::snprintf(buf, sizeof(buf), "%s %llu", f.log_label,
                    static_cast<unsigned long long>(s.*(f.count)));
    } else {
      std::snprintf(buf, sizeof(buf), "%s %.0f", f.log_label, s.*(f.value) * f.log_scale);
    }
    if (!out.empty()) out += ", ";
    out += buf;
    if (f.log_unit[0] != '\0') out += std::string(" ") + f.log_unit;
  }
  return out;
}

}  // namespace hm::link
