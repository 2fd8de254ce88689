/// @file
/// BridgeCore: the facade's message handling and command stream (bridge_core.hpp).
#include "hm/bridge/link/bridge_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "hm/bridge/link/wire.hpp"

namespace hm::link {
namespace {

SessionConfig session_config(const BridgeConfig& c) {
  SessionConfig s;
  s.ping_period_s = c.ping_period_s;
  s.hello_request_period_s = c.hello_request_period_s;
  return s;
}

fusion::OdometryFusionConfig fusion_config(const BridgeConfig& c) {
  fusion::OdometryFusionConfig f;
  f.ekf = c.ekf;
  f.gyro_var_rad2_s2 = c.gyro_var_rad2_s2;
  f.odom_quantum_rad = c.odom_quantum_rad;
  f.odom_quantum_m = c.odom_quantum_m;
  return f;
}

mapping::ExplorationControlConfig exploration_config(const BridgeConfig& c) {
  mapping::ExplorationControlConfig e;
  e.explore = c.explore;
  e.plan_period_s = c.plan_period_s;
  e.warmup_s = c.explore_warmup_s;
  e.max_waypoints = c.max_waypoints;
  return e;
}

}  // namespace

BridgeCore::BridgeCore(BridgeConfig cfg, fusion::ImuSource* imu)
    : cfg_(std::move(cfg)),
      imu_(imu),
      map_(cfg_.map),
      session_(session_config(cfg_), cfg_.log),
      fusion_(fusion_config(cfg_)),
      slam_(cfg_.slam, fusion_,
            [this](const mapping::Pose2& before, const mapping::Pose2& after) {
              registration_.on_fused_pose_jumped(before, after);
            }),
      corrections_(cfg_.pose_correction_hz, cfg_.odom_quantum_rad),
      exploration_(exploration_config(cfg_)) {
  map_.keep_readings(cfg_.refine_map);
}

BridgeCore::~BridgeCore() = default;

void BridgeCore::refine_map() {
  if (cfg_.refine_map) map_.rerender_knowing_walls();
}

void BridgeCore::log(const std::string& line) const {
  if (cfg_.log) cfg_.log(line);
}

// ---------------------------------------------------------------- receive side

void BridgeCore::on_bytes(const uint8_t* data, size_t n, double now_s) {
  last_now_s_ = now_s;
  session_.on_bytes(data, n, now_s, *this);
}

void BridgeCore::on_hello(const proto::Hello& h, double /*now_s*/) {
  const std::string board(h.board_name, strnlen(h.board_name, sizeof(h.board_name)));
  log("firmware: board '" + board + "', mcu " + std::to_string(h.mcu_id) + ", grid " +
      std::to_string(h.grid_w_cells) + "x" + std::to_string(h.grid_h_cells) + " cells of " +
      std::to_string(h.cell_mm) + " mm, " + std::to_string(h.sonar_count) + " sonars, build " +
      hex32(h.build_id));
  if (std::lround(cfg_.map.resolution_m * 1000.0) != h.cell_mm) {
    log("warning: firmware cells are " + std::to_string(h.cell_mm) + " mm but the map's are " +
        std::to_string(cfg_.map.resolution_m * 1000.0) +
        " mm: strips and deltas are not merged into the counts layer");
  }
  // The window is sent again in full after this Hello (MapSnapshotRequest below).
  window_.reset(h.grid_w_cells, h.grid_h_cells);
  if (!cfg_.sonar_mounts.empty()) {
    registration_.set_mounts(cfg_.sonar_mounts);
    have_mounts_ = true;
  }
  // A Hello on a live link: the board reset (confirmed in on_telemetry when its clock restarts)
  // or it answers our HelloRequest. Either way mode and path are sent again.
  mode_sent_ = false;
  if (!have_strip_epoch_) {
    strip_epoch_ = h.strip_epoch;  // the numbering the tracker starts with
    have_strip_epoch_ = true;
  }
  if (strips_await_hello_) {
    // The first Hello since the reset was detected says how the new boot numbers its strips: on
    // with the tracker's numbering only under the same epoch (a boot that restarted at 0 and
    // reset again before its Hello got here has a new one) and not after a power-on.
    const bool continues =
        h.strip_epoch == strip_epoch_ && (h.reset_cause_flags & proto::kResetPowerOn) == 0;
    strips_.on_board_reset(continues);
    strip_epoch_ = h.strip_epoch;
    strips_await_hello_ = false;
    counters_.boots_continuing_strips += continues ? 1u : 0u;
    counters_.boots_restarting_strips += continues ? 0u : 1u;
    log(continues ? "firmware: the new boot kept its unacked strips and continues their numbering"
                  : "firmware: the new boot numbers its strips from 0 (unacked strips lost)");
  }
  snapshot_requested_ = false;
}

void BridgeCore::on_sonar_mounts(const proto::SonarMounts& m) {
  if (!cfg_.sonar_mounts.empty()) return;  // the configuration overrides the firmware
  registration_.set_mounts(sonar_mounts(m, cfg_.sonar_half_angle_rad));
  if (!have_mounts_) {
    log("firmware: " + std::to_string(m.count) + " sonar mount(s): origin (" +
        std::to_string(m.origin_x_mm) + ", " + std::to_string(m.origin_y_mm) + ") mm, radius " +
        std::to_string(m.radius_mm) + " mm, bearings from " + std::to_string(m.first_bearing_bam) +
        " in steps of " + std::to_string(m.step_bam) + " bam");
  }
  have_mounts_ = true;
}

void BridgeCore::on_pong(uint32_t fw_time_ms, double sent_s, double now_s) {
  fusion_.on_pong(fw_time_ms, sent_s, now_s);
}

void BridgeCore::board_reset() {
  ++counters_.board_resets;
  log("firmware: board reset detected (clock restarted); map and fused pose kept, "
      "re-registering the firmware pose");
  fusion_.on_board_reset();
  registration_.clear();
  corrections_.on_board_reset();
  // Strips wait for a Hello of the new boot (asked for here: the one it sent at boot may have come
  // before the clock restart gave the reset away, or been lost), which says whether their
  // numbering restarted; until then they are neither applied nor acked, so the board resends them.
  strips_await_hello_ = true;  // poll() asks for the Hello until it comes
  mode_sent_ = false;
}

void BridgeCore::pump_imu(double t_s) {
  if (fusion_.imu_queued_after(t_s)) return;  // the source is already read past t_s
  while (imu_ != nullptr) {
    fusion::ImuSample s;
    const Status st = imu_->next(s);
    if (st == Status::Empty) break;
    if (st != Status::Ok) {
      log("imu: " + imu_->last_error() + " (IMU disabled)");
      imu_ = nullptr;
      break;
    }
    fusion_.push_imu(s);
    if (s.time_s > t_s) break;  // the rest belongs to later odometry intervals
  }
}

void BridgeCore::on_telemetry(const proto::Telemetry& t, double now_s) {
  ++counters_.telemetry;
  const mapping::Pose2 fw = firmware_pose(t.x_mm, t.y_mm, t.heading_bam);
  if (fusion_.clock_restarted(t.time_ms)) board_reset();  // even if Hello was lost
  const double t_s = fusion_.sync_clock(t.time_ms, now_s);
  exploration_.on_odometry(now_s);
  pump_imu(t_s);
  fusion_.on_odometry(
      t_s, fw,
      fusion::WheelReport{t.enc_left_counts, t.enc_right_counts,
                          t.motor_left_permille == 0 && t.motor_right_permille == 0});
  const mapping::Pose2 fused = fusion_.pose();
  registration_.add_pose(t.time_ms, fw, fused);
  record_trajectory(t, t_s, fw, fused);
  if (const auto c = corrections_.due(t, fused, now_s)) {
    const uint8_t seq = session_.send(*c);
    corrections_.sent(*c, t, seq, now_s);
  }
}

void BridgeCore::record_trajectory(const proto::Telemetry& t, double t_s, const mapping::Pose2& fw,
                                   const mapping::Pose2& fused) {
  // One trajectory point per centimetre or degree of motion: a robot at rest adds nothing.
  bool moved = trajectory_.empty();
  if (!moved) {
    const mapping::Pose2& last = trajectory_.back().fused;
    const double step_m = std::hypot(fused.x_m - last.x_m, fused.y_m - last.y_m);
    moved = step_m >= 0.01 ||
            std::fabs(geo::wrap_rad(fused.theta_rad - last.theta_rad)) >= geo::kPi / 180.0;
    if (moved) distance_m_ += step_m;
  }
  if (moved) trajectory_.push_back(TrajectoryPoint{t_s, t.time_ms, fw, fused});
}

void BridgeCore::on_scan(const proto::SonarScan& s) {
  ++counters_.sonar_scans;
  if (!have_mounts_) {
    // The SonarMounts after the Hello was lost: ask again (the firmware answers with both).
    ++counters_.scans_without_mounts;
    session_.request_hello(last_now_s_);
    return;
  }
  std::vector<mapping::RangeReading> readings = range_readings(s);
  if (hold_.active && !keep_first_at_rest(readings)) return;
  const mapping::Pose2 fw = firmware_pose(s.x_mm, s.y_mm, s.heading_bam);
  if (slam_.enabled() && fusion_.started()) {
    slam_.on_batch(s.time_ms / 1000.0, registration_.fused_at(s.time_ms, fw),
                   registration_.mounts(), readings.data(), readings.size(), map_);
  }
  counters_.sonar_readings_used +=
      registration_.integrate(map_, s.time_ms, fw, readings.data(), readings.size());
}

void BridgeCore::on_strip(const proto::GridStrip& s) {
  ++counters_.strips_received;
  if (strips_await_hello_) {
    ++counters_.strips_deferred;
    return;
  }
  proto::StripAck ack;
  ack.strip_seq = s.strip_seq;
  session_.send(ack);
  ++counters_.strips_acked;
  if (!strips_.on_strip(s.strip_seq)) return;
  if (std::lround(cfg_.map.resolution_m * 1000.0) != session_.hello().cell_mm) return;
  map_.apply_strip(count_strip(s));
  ++counters_.strips_applied;
}

void BridgeCore::on_delta(const proto::GridDelta& d) {
  ++counters_.grid_deltas;
  window_.apply(d);
  const proto::Hello& h = session_.hello();
  if (h.grid_w_cells == 0 || std::lround(cfg_.map.resolution_m * 1000.0) != h.cell_mm) return;
  for (const CountCell& c : count_cells(d, h.grid_w_cells)) map_.set_count_code(c.cell, c.code);
}

void BridgeCore::on_ack(const proto::Ack& a) {
  const Status result = static_cast<Status>(a.result);
  for (PendingCommand* p : {&mode_cmd_, &path_cmd_}) {
    if (p->pending && p->type == a.acked_type && p->seq == a.acked_seq) p->pending = false;
  }
  if (a.acked_type == static_cast<uint8_t>(proto::MsgType::PoseCorrection)) {
    // From now on the firmware reports poses shifted by an applied correction.
    if (const auto shift = corrections_.on_ack(a.acked_seq, result == Status::Ok)) {
      fusion_.on_firmware_pose_shifted(shift->dx_m, shift->dy_m, shift->dtheta_rad);
      registration_.on_firmware_pose_shifted(shift->dx_m, shift->dy_m, shift->dtheta_rad);
    }
    return;
  }
  if (result == Status::Ok) return;
  ++counters_.commands_rejected;
  if (a.acked_type == static_cast<uint8_t>(proto::MsgType::Waypoints) && result == Status::Full &&
      exploration_.halve_waypoints()) {
    log("firmware: waypoint list full, sending at most " +
        std::to_string(exploration_.max_waypoints()));
    send_waypoints();
    return;
  }
  log("firmware rejected " +
      std::string(proto::msg_type_name(static_cast<proto::MsgType>(a.acked_type))) + " (seq " +
      std::to_string(a.acked_seq) + "): status " + std::to_string(a.result));
}

void BridgeCore::on_status_log(const proto::StatusLog& s) {
  ++counters_.firmware_status_logs;
  FirmwareHealth& f = health_;
  // The firmware's overrun counter restarts at each boot and wraps modulo 65536: sum differences,
  // from 0 after a Boot log or a counter that went backwards (a Boot log lost on the link).
  if (static_cast<proto::EventId>(s.event_id) == proto::EventId::Boot) f.last_overruns = 0;
  const auto step = static_cast<uint16_t>(s.loop_overruns - f.last_overruns);
  f.loop_overruns += step < 0x8000U ? step : s.loop_overruns;
  f.last_overruns = s.loop_overruns;
  f.worst_tick_us = std::max(f.worst_tick_us, s.worst_tick_us);
  f.min_free_stack_bytes =
      f.reported ? std::min(f.min_free_stack_bytes, s.free_stack_bytes) : s.free_stack_bytes;
  f.reported = true;
  switch (static_cast<proto::EventId>(s.event_id)) {
    case proto::EventId::StripDropped:
      ++counters_.strips_dropped_by_firmware;
      log("firmware: strip " + std::to_string(s.value) + " dropped before it was acknowledged");
      break;
    case proto::EventId::AssertFailed:
      log("firmware: reset by assertion " + hex32(static_cast<uint32_t>(s.value)));
      break;
    case proto::EventId::Boot:
      log("firmware: boot, reset cause flags " + hex32(static_cast<uint32_t>(s.value)));
      break;
    default:
      break;
  }
}

// ---------------------------------------------------------------- send side

void BridgeCore::send_mode(uint8_t mode) {
  proto::Mode m;
  m.mode = mode;
  mode_cmd_ =
      PendingCommand{true, static_cast<uint8_t>(proto::MsgType::Mode), session_.send(m), -1.0};
  mode_ = mode;
  mode_sent_ = true;
}

void BridgeCore::send_waypoints() {
  const std::vector<mapping::Point2>& wps = exploration_.waypoints();
  // One waypoint with a final heading: a Goal, so the firmware turns to it on arrival (a turn in
  // place when the point is where the robot stands: the explorer's sweeps, facing a frontier).
  if (exploration_.has_final_heading() && wps.size() == 1) {
    proto::Goal g{};
    g.x_mm = geo::mm_of_m(wps[0].x_m);
    g.y_mm = geo::mm_of_m(wps[0].y_m);
    g.heading_bam = geo::bam_of_rad(exploration_.final_heading_rad());
    g.flags = proto::kGoalHasHeading;
    path_cmd_ =
        PendingCommand{true, static_cast<uint8_t>(proto::MsgType::Goal), session_.send(g), -1.0};
    ++counters_.waypoint_messages;
    return;
  }
  proto::Waypoints w{};
  w.flags = 0;  // replace
  const size_t n =
      std::min(wps.size(), std::min(exploration_.max_waypoints(), proto::Waypoints::kMaxPoints));
  w.count = static_cast<uint8_t>(n);
  for (size_t i = 0; i < n; ++i)
    w.points[i] = proto::Waypoint{geo::mm_of_m(wps[i].x_m), geo::mm_of_m(wps[i].y_m)};
  path_cmd_ =
      PendingCommand{true, static_cast<uint8_t>(proto::MsgType::Waypoints), session_.send(w), -1.0};
  ++counters_.waypoint_messages;
}

void BridgeCore::plan(double now_s) {
  switch (exploration_.plan(map_, fusion_.pose(), now_s)) {
    case mapping::ExploreAction::Done:
      log("exploration done (" + exploration_.explorer()->name() + "): " + exploration_.reason());
      send_waypoints();
      send_mode(static_cast<uint8_t>(proto::RobotMode::Idle));
      break;
    case mapping::ExploreAction::SendWaypoints:
      send_waypoints();
      break;
    case mapping::ExploreAction::None:
      break;
  }
}

void BridgeCore::resend_unacked(double now_s) {
  // A byte fault that destroys a Mode, Goal or Waypoints frame (or its Ack) would otherwise leave
  // the firmware on an old command until the plan changes: with an unchanged plan, for good.
  // Sending the current command again is harmless (a path or goal replaces the last one).
  for (PendingCommand* p : {&mode_cmd_, &path_cmd_}) {
    if (!p->pending) continue;
    if (p->sent_s < 0.0) {
      p->sent_s = now_s;
      continue;
    }
    if (now_s - p->sent_s < cfg_.command_retry_s) continue;
    ++counters_.commands_resent;
    if (p == &mode_cmd_) {
      send_mode(mode_);
    } else {
      send_waypoints();
    }
  }
}

void BridgeCore::poll(double now_s, std::vector<uint8_t>& tx_out) {
  session_.request_hello_if_due(now_s);
  if (strips_await_hello_) session_.request_hello(now_s);  // rate-limited: until one arrives
  if (session_.linked()) {
    if (!snapshot_requested_) {
      proto::MapSnapshotRequest m;
      m.flags = 0;
      session_.send(m);
      snapshot_requested_ = true;
    }
    if (!mode_sent_) {
      const proto::RobotMode mode = exploration_.done()      ? proto::RobotMode::Idle
                                    : exploration_.enabled() ? proto::RobotMode::Goal
                                                             : proto::RobotMode::Explore;
      send_mode(static_cast<uint8_t>(mode));
      if (!exploration_.waypoints().empty()) send_waypoints();
    }
    session_.ping_if_due(now_s);
    // No plan before the sonar mounts are known: until then every scan is dropped, and a plan
    // (with its sweeps in place) would take the empty map for a look at the robot's surroundings.
    if (!rest_hold(now_s) && fusion_.started() && have_mounts_ && exploration_.due(now_s)) {
      plan(now_s);
    }
    resend_unacked(now_s);
  }
  if (cfg_.stats_log_period_s > 0.0 && now_s >= next_stats_s_) {
    if (next_stats_s_ > 0.0) log(stats_line());
    next_stats_s_ = now_s + cfg_.stats_log_period_s;
  }
  session_.flush(tx_out);
}

}  // namespace hm::link
