/// @file
/// BridgeCore's counters snapshot, log line and report (bridge_core.hpp).
#include <cstdio>
#include <cstring>

#include "hm/bridge/link/bridge_core.hpp"

namespace hm::link {

const LinkStats& BridgeCore::stats() const {
  LinkStats& s = stats_;
  const proto::LinkCounters<uint32_t>& d = session_.decoder_counters();
  s.frames_ok = d.frames_ok;
  s.crc_errors = d.crc_errors;
  s.oversize_frames = d.oversize_frames;
  s.framing_errors = d.framing_errors;
  s.version_errors = d.version_errors;
  s.type_errors = d.type_errors;
  s.seq_gaps = d.seq_gaps;
  s.frames_lost = d.frames_lost;
  s.duplicates = d.duplicates;
  s.resyncs = d.resyncs;
  const SessionCounters& l = session_.counters();
  s.bytes_rx = l.bytes_rx;
  s.bytes_tx = l.bytes_tx;
  s.decode_errors = l.decode_errors;
  s.frames_ignored = l.frames_ignored;
  s.hellos = l.hellos;
  s.handshake_refusals = l.handshake_refusals;
  s.transport_reopens = l.transport_reopens;
  s.pings_sent = l.pings_sent;
  s.pongs = l.pongs;
  s.last_rtt_s = l.last_rtt_s;
  const Counters& c = counters_;
  s.board_resets = c.board_resets;
  s.telemetry = c.telemetry;
  s.sonar_scans = c.sonar_scans;
  s.sonar_readings_used = c.sonar_readings_used;
  s.scans_without_mounts = c.scans_without_mounts;
  s.grid_deltas = c.grid_deltas;
  s.strips_received = c.strips_received;
  s.strips_deferred = c.strips_deferred;
  s.boots_continuing_strips = c.boots_continuing_strips;
  s.boots_restarting_strips = c.boots_restarting_strips;
  s.strips_applied = c.strips_applied;
  s.strips_acked = c.strips_acked;
  s.strips_dropped_by_firmware = c.strips_dropped_by_firmware;
  s.commands_rejected = c.commands_rejected;
  s.commands_resent = c.commands_resent;
  s.waypoint_messages = c.waypoint_messages;
  s.firmware_status_logs = c.firmware_status_logs;
  s.strips_duplicate = strips_.duplicates();
  s.strip_seq_gaps = strips_.seq_gaps();
  s.strips_missing = strips_.missing();
  const CorrectionCounters& pc = corrections_.counters();
  s.pose_corrections_sent = pc.sent;
  s.pose_corrections_applied = pc.applied;
  s.pose_corrections_rejected = pc.rejected;
  s.plans = exploration_.plans();
  s.imu_samples = fusion_.imu_samples();
  s.gyro_gated_intervals = fusion_.gyro_gated_intervals();
  s.rest_intervals = fusion_.rest_intervals();
  s.rest_holds = counters_.rest_holds;
  s.bias_resets = fusion_.bias_resets();
  s.readings_repeated_at_rest = counters_.readings_repeated_at_rest;
  return s;
}

std::string BridgeCore::stats_line() const {
  const mapping::Pose2 p = fused_pose();
  char buf[160];
  std::snprintf(buf, sizeof(buf), "; pose (%.2f, %.2f) m %.0f deg, %.2f m driven", p.x_m, p.y_m,
                p.theta_rad * geo::kRadToDeg, distance_m_);
  return "link: " + link_stats_line(stats()) + buf;
}

nlohmann::ordered_json BridgeCore::report_json() const {
  nlohmann::ordered_json j;
  const proto::Hello& h = session_.hello();
  j["linked"] = session_.linked();
  j["handshake_error"] = session_.handshake_error();
  j["firmware"] = {
      {"board", std::string(h.board_name, strnlen(h.board_name, sizeof(h.board_name)))},
      {"mcu_id", h.mcu_id},
      {"build_id", hex32(h.build_id)},
      {"grid_w_cells", h.grid_w_cells},
      {"grid_h_cells", h.grid_h_cells},
      {"cell_mm", h.cell_mm},
      {"sonar_count", h.sonar_count}};
  // The board's own window as the GridDeltas alone gave it (window.pgm / window.png).
  j["window"] = {{"received", window_.valid()},
                 {"origin_x_cells", window_.origin_x_cells()},
                 {"origin_y_cells", window_.origin_y_cells()},
                 {"w_cells", window_.width_cells()},
                 {"h_cells", window_.height_cells()},
                 {"observed_cells", window_.observed_cells()}};
  j["explore"] = exploration_.strategy();
  j["exploration_done"] = exploration_.done();
  j["exploration_reason"] = exploration_.reason();
  // The explorer's account: frontiers left and why, recoveries.
  if (exploration_.explorer() != nullptr && exploration_.explorer()->summary() != nullptr) {
    j["exploration"] = mapping::summary_json(*exploration_.explorer()->summary());
  }
  j["distance_m"] = distance_m_;
  const mapping::Pose2 p = fused_pose();
  j["fused_pose"] = {p.x_m, p.y_m, p.theta_rad};
  j["link"] = link_stats_json(stats());
  const FirmwareHealth& f = health_;
  j["firmware_health"] = {
      {"resets", counters_.board_resets},
      {"status_logs", counters_.firmware_status_logs},
      {"loop_overruns", f.loop_overruns},
      {"worst_tick_us", f.worst_tick_us},
      {"min_free_stack_bytes", f.reported ? nlohmann::ordered_json(f.min_free_stack_bytes)
                                          : nlohmann::ordered_json(nullptr)},
      {"reset_cause_flags", h.reset_cause_flags},
      {"last_assert_id", h.last_assert_id}};
  const fusion::Ekf& ekf = fusion_.ekf();
  const fusion::MeasCounters& g = ekf.counters(fusion::Meas::Gyro);
  j["ekf"] = {{"gyro_applied", g.applied},
              {"gyro_gated", g.gated},
              {"gyro_stale", g.stale},
              {"gyro_bias_rad_s", fusion_.started() ? ekf.gyro_bias_rad_s() : 0.0},
              {"pose_applied", ekf.counters(fusion::Meas::Pose).applied},
              {"pose_gated", ekf.counters(fusion::Meas::Pose).gated}};
  j["slam"] = slam_.report_json();
  const mapping::SonarModelParams& sm = map_.config().sonar;
  j["sonar_model"] = {{"range_sigma_frac", sm.range_sigma_frac},
                      {"range_sigma_min_m", sm.range_sigma_min_m},
                      {"max_range_m", sm.max_range_m},
                      {"refined_at_end", cfg_.refine_map},
                      {"readings_kept", map_.kept_readings()}};
  return j;
}

}  // namespace hm::link
