// Firmware app, wire protocol side: receiving and obeying bridge commands, sending Hello,
// Telemetry, StatusLog, Ack and Pong. Garbage (bad frames, undecodable or unexpected messages) is
// counted in AppStatus::rx_rejected and otherwise ignored; only valid frames keep the link alive.
#include <string.h>

#include "app_state.hpp"
#include "hm/core/flash.hpp"
#include "hm/core/util.hpp"
#include "hm/hal/system.hpp"

#ifndef HM_CFG_BUILD_ID
#define HM_CFG_BUILD_ID 0UL
#endif

namespace hm {
namespace app {
namespace {

void bump(uint16_t& c) {
  if (c != 0xFFFFu) ++c;
}

void send_ack(const proto::Frame& f, Status result) {
  proto::Ack ack;
  ack.acked_type = static_cast<uint8_t>(f.type);
  ack.acked_seq = f.seq;
  ack.result = static_cast<uint8_t>(result);
  link_send(ack);
}

Status on_goal(const proto::Goal& g) {
  App& a = g_app;
  a.waypoints[0] = proto::Waypoint{g.x_mm, g.y_mm};
  a.wp_count = 1;
  a.wp_index = 0;
  a.goal_seq = static_cast<uint8_t>(a.goal_seq + 1u);
#if HM_CFG_APP_SQUARE
  a.goal_has_heading = (g.flags & proto::kGoalHasHeading) != 0;
  a.goal_heading_bam = g.heading_bam;
  a.final_turn = false;
#endif  // without the motion executor the heading is ignored: the robot stops at the point
  return Status::Ok;
}

Status on_waypoints(const proto::Waypoints& w) {
  App& a = g_app;
  const bool append = (w.flags & proto::kWaypointsAppend) != 0;
#if HM_CFG_APP_SQUARE
  a.goal_has_heading = false;
  a.final_turn = false;
#endif
  if (!append) {
    a.wp_count = 0;
    a.wp_index = 0;
    a.goal_seq = static_cast<uint8_t>(a.goal_seq + 1u);
  } else if (a.wp_index >= a.wp_count) {
    // Appending to a finished path: start over with the new points.
    a.wp_count = 0;
    a.wp_index = 0;
    a.goal_seq = static_cast<uint8_t>(a.goal_seq + 1u);
  }
  // Drop reached points first so an append has room.
  if (a.wp_index > 0) {
    const uint8_t left = static_cast<uint8_t>(a.wp_count - a.wp_index);
    memmove(a.waypoints, a.waypoints + a.wp_index, left * sizeof(proto::Waypoint));
    a.wp_count = left;
    a.wp_index = 0;
  }
  if (a.wp_count + w.count > kMaxWaypoints) return Status::Full;
  for (uint8_t i = 0; i < w.count; ++i) a.waypoints[a.wp_count++] = w.points[i];
  return Status::Ok;
}

Status on_velocity(const proto::Velocity& v) {
  App& a = g_app;
  a.manual = velocity_to_duty(v.v_mm_s, v.omega_mrad_s, flash_read(kAppBehaviourConfig));
  a.manual_until_ms = a.now_ms + (v.timeout_ms != 0 ? v.timeout_ms : kVelocityTimeoutMs);
  return Status::Ok;
}

#if HM_CFG_APP_STRIP_RESTORE
Status on_strip_restore(const proto::StripRestore& r) {
  if (r.length_cells > kGridStripMaxCells) return Status::Invalid;  // longer than any window here
  EvictedStrip s;
  s.x0_cells = r.origin_x_cells;
  s.y0_cells = r.origin_y_cells;
  s.axis = r.axis == static_cast<uint8_t>(proto::StripAxis::Column) ? kStripAlongY : kStripAlongX;
  s.len = r.length_cells;
  memset(s.packed, 0, sizeof(s.packed));
  memcpy(s.packed, r.cells_packed, (r.length_cells + 1u) / 2u);
  const Status st = grid().restore_strip(s);
  return st == Status::OutOfWindow ? Status::Ok : st;  // an area no longer in view: nothing to do
}
#endif

// Decodes the payload into a message of type M and runs @p handle; Acks the result. Returns false
// when the payload did not decode (counted as garbage, Acked with the decode status). noinline:
// one message is live at a time, but inlined into link_poll() every type's would share its frame.
template <typename M, typename H>
__attribute__((noinline)) bool handle(const proto::Frame& f, H handle_fn, bool ack) {
  M m;
  const Status s = proto::decode_message(f, &m);
  if (s != Status::Ok) {
    send_ack(f, s);
    return false;
  }
  const Status r = handle_fn(m);
  if (ack) send_ack(f, r);
  return true;
}

void on_frame(const proto::Frame& f) {
  App& a = g_app;
  bool ok = true;
  switch (f.type) {
    case proto::MsgType::HelloRequest:
      ok = handle<proto::HelloRequest>(
          f,
          [](const proto::HelloRequest&) {
            send_hello();
            return Status::Ok;
          },
          false);
      break;
    case proto::MsgType::Goal:
      ok = handle<proto::Goal>(f, on_goal, true);
      break;
    case proto::MsgType::Waypoints:
      ok = handle<proto::Waypoints>(f, on_waypoints, true);
      break;
    case proto::MsgType::Velocity:
      ok = handle<proto::Velocity>(f, on_velocity, false);
      break;
    case proto::MsgType::Mode:
      ok = handle<proto::Mode>(
          f, [](const proto::Mode& m) { return set_robot_mode(m.mode); }, true);
      break;
    case proto::MsgType::PoseCorrection:
      ok = handle<proto::PoseCorrection>(f, apply_pose_correction, true);
      break;
#if HM_CFG_APP_DELTAS
    case proto::MsgType::MapSnapshotRequest:
      ok = handle<proto::MapSnapshotRequest>(
          f,
          [](const proto::MapSnapshotRequest&) {
            g_app.deltas.invalidate_all(grid());
            return Status::Ok;
          },
          true);
      break;
#endif
#if HM_CFG_APP_GRID
    case proto::MsgType::StripAck:
      ok = handle<proto::StripAck>(
          f,
          [](const proto::StripAck& s) {
            strips().ack(s.strip_seq);
            return Status::Ok;
          },
          false);
      break;
#endif
#if HM_CFG_APP_STRIP_RESTORE
    case proto::MsgType::StripRestore:
      ok = handle<proto::StripRestore>(f, on_strip_restore, true);
      break;
#endif
    case proto::MsgType::Ping:
      ok = handle<proto::Ping>(
          f,
          [](const proto::Ping& p) {
            proto::Pong pong;
            pong.token = p.token;
            pong.time_ms = g_app.now_ms;
            link_send(pong);
            return Status::Ok;
          },
          false);
      break;
    default:
      ok = false;  // a firmware -> bridge type coming back: echo or crossed wires
      break;
  }
  if (ok) {
    bump(a.status.rx_frames);
    a.last_rx_ms = a.now_ms;
  } else {
    bump(a.status.rx_rejected);
  }
}

}  // namespace

// noinline: one frame for every message type's send, not one inlined into each caller's.
__attribute__((noinline)) bool link_send_payload(proto::MsgType type, proto::PayloadWriter write,
                                                 const void* msg) {
  App& a = g_app;
  const hal::UartTxWindow w = hal::uart_tx_window();
  size_t wire_bytes = 0;
  if (proto::encode_frame(type, write, msg, a.tx_seq, proto::ByteSpan{w.ring, w.mask, w.start},
                          w.free_bytes, &wire_bytes) != Status::Ok) {
    bump(a.status.tx_dropped);
    return false;
  }
  hal::uart_tx_commit(static_cast<uint16_t>(wire_bytes));
  a.tx_seq = static_cast<uint8_t>(a.tx_seq + 1u);
  bump(a.status.tx_frames);
  return true;
}

// noinline: under link-time optimisation (the uno build) this frame (decoded messages, ~120 B)
// would be merged into main()'s and stay live under every task.
__attribute__((noinline)) void link_poll() {
  App& a = g_app;
  uint8_t chunk[16];
  for (;;) {
    const uint16_t n = hal::uart_read(chunk, sizeof(chunk));
    if (n == 0) break;
    for (uint16_t i = 0; i < n; ++i) {
      proto::Frame f;
      const Status s = a.rx.push(chunk[i], &f);
      if (s == Status::Ok) {
        on_frame(f);
      } else if (s != Status::Empty) {
        bump(a.status.rx_rejected);
      }
    }
  }
}

void send_hello() {
  App& a = g_app;
  proto::Hello h;
  memset(&h, 0, sizeof(h));
  h.protocol_version = proto::kProtocolVersion;
  h.schema_hash = proto::kSchemaHash;
  h.mcu_id = HM_CFG_MCU_ID;
  flash_strncpy(h.board_name, HM_FLASH_STR(HM_CFG_BOARD_NAME), sizeof(h.board_name));
  h.grid_w_cells = HM_CFG_APP_GRID ? kGridW : 0;
  h.grid_h_cells = HM_CFG_APP_GRID ? kGridH : 0;
  h.cell_mm = kGridCellMm;
  h.count_max = kGridCeiling;
  h.sonar_count = kSonarCount;
  h.build_id = HM_CFG_BUILD_ID;
  h.reset_cause_flags = a.boot.reset_cause_flags;
  h.last_assert_id = a.boot.last_assert_id;
#if HM_CFG_APP_GRID
  h.strip_epoch = strips().epoch();
#endif
  link_send(h);
  a.mounts_due = true;
  send_mounts_if_due();
}

bool send_mounts_if_due() {
  App& a = g_app;
  if (!a.mounts_due) return true;
  if (!link_has_room()) return false;
  proto::SonarMounts m;
  m.count = kRangeSlots;
  m.origin_x_mm = kSonarOriginXMm;
  m.origin_y_mm = kSonarOriginYMm;
  m.radius_mm = kSonarRingMm;
  m.first_bearing_bam =
      kSonarSweep ? static_cast<uint16_t>(kSweepScheduleDefaults.sweep_min_bam) : 0u;
  m.step_bam = kSonarSweep ? kSweepScheduleDefaults.sweep_step_bam
                           : static_cast<uint16_t>(65536u / kSonarCount);
  a.mounts_due = !link_send(m);
  return !a.mounts_due;
}

void send_telemetry() {
  App& a = g_app;
  const PoseMm p = current_pose();
  const Pose& now = a.odo.pose();
  proto::Telemetry t;
  t.time_ms = a.odo_ms;  // the pose's time, not the send time (the bridge aligns the gyro to it)
  t.x_mm = p.x_mm;
  t.y_mm = p.y_mm;
  t.heading_bam = p.heading_bam;
  const WheelCounts tot = a.enc.total();
  t.enc_left_counts = tot.left;
  t.enc_right_counts = tot.right;
  t.motor_left_permille = static_cast<int16_t>(
      div_round_i32(static_cast<int32_t>(a.status.motors.left_duty) * 1000, kMotorDutyMax));
  t.motor_right_permille = static_cast<int16_t>(
      div_round_i32(static_cast<int32_t>(a.status.motors.right_duty) * 1000, kMotorDutyMax));
  switch (a.status.winner) {
    case BehaviourId::Collision:
      t.behaviour_id = static_cast<uint8_t>(proto::BehaviourId::Escape);
      break;
    case BehaviourId::Avoid:
      t.behaviour_id = static_cast<uint8_t>(proto::BehaviourId::Avoid);
      break;
    case BehaviourId::Goal:
      t.behaviour_id = static_cast<uint8_t>(proto::BehaviourId::GoalSeek);
      break;
    case BehaviourId::Light:
      t.behaviour_id = static_cast<uint8_t>(proto::BehaviourId::Light);
      break;
    case BehaviourId::Wander:
      t.behaviour_id = static_cast<uint8_t>(proto::BehaviourId::Wander);
      break;
    case BehaviourId::Manual:
      t.behaviour_id = static_cast<uint8_t>(proto::BehaviourId::Manual);
      break;
    default:
      t.behaviour_id =
          static_cast<uint8_t>(a.robot_mode == static_cast<uint8_t>(proto::RobotMode::Square)
                                   ? proto::BehaviourId::Square
                                   : proto::BehaviourId::None);
      break;
  }
  t.mode = a.robot_mode;
  uint8_t flags = 0;
  const uint16_t avoid_mm = flash_read(kAppBehaviourConfig.avoid_mm);
  for (uint8_t i = 0; i < kRangeSlots; ++i) {
    if (a.range_mm[i] < avoid_mm) {
      flags = static_cast<uint8_t>(flags | (1u << (kSonarSweep ? 0 : (i & 7u))));
    }
  }
  t.obstacle_flags = flags;
  // Speeds from the pose change since the previous Telemetry.
  const uint32_t dt_ms = a.now_ms - a.telemetry_ms;
  t.v_mm_s = 0;
  t.omega_mrad_s = 0;
  if (dt_ms > 0 && dt_ms < 10000u) {
    const int32_t dx_mm = round_shift_i32(now.x_mm_q8 - a.telemetry_pose.x_mm_q8, 8);
    const int32_t dy_mm = round_shift_i32(now.y_mm_q8 - a.telemetry_pose.y_mm_q8, 8);
    const int32_t along_mm =
        mul_q15(dx_mm, cos_q15(p.heading_bam)) + mul_q15(dy_mm, sin_q15(p.heading_bam));
    const int32_t dh_bam = bam_diff(p.heading_bam, heading_bam(a.telemetry_pose));
    const int32_t dt = static_cast<int32_t>(dt_ms);
    t.v_mm_s =
        static_cast<int16_t>(clamp<int32_t>(div_round_i32(along_mm * 1000, dt), -32767, 32767));
    // bam -> mrad: * 2 pi * 1000 / 65536 = * 6283 / 65536; then per second.
    const int32_t dh_mrad = div_round_i32(dh_bam * 6283, 65536);
    t.omega_mrad_s =
        static_cast<int16_t>(clamp<int32_t>(div_round_i32(dh_mrad * 1000, dt), -32767, 32767));
  }
  a.telemetry_pose = now;
  a.telemetry_ms = a.now_ms;
  link_send(t);
}

void send_status_log(uint16_t event_id, int32_t value) {
  App& a = g_app;
  const proto::LinkCounters<uint16_t>& c = a.rx.counters();
  proto::StatusLog s;
  s.time_ms = a.now_ms;
  s.event_id = event_id;
  s.value = value;
  s.free_stack_bytes = hal::stack_free_bytes();
  s.loop_overruns = a.sched.total_overruns();
  s.worst_tick_us = a.worst_tick_us;
  s.rejected_readings = a.status.sonar_rejected;
  s.rx_crc_errors = c.crc_errors;
  s.rx_seq_gaps = c.seq_gaps;
  s.rx_framing_errors =
      static_cast<uint16_t>(c.oversize_frames + c.framing_errors + c.version_errors);
  s.tx_dropped_frames = a.status.tx_dropped;
  link_send(s);
}

void post_event(proto::EventId id, int32_t value) {
  App& a = g_app;
  if (a.event_count == kEventQueue) {
    memmove(a.events, a.events + 1, (kEventQueue - 1u) * sizeof(PendingEvent));
    --a.event_count;
  }
  a.events[a.event_count++] = PendingEvent{static_cast<uint16_t>(id), value};
}

void flush_events() {
  App& a = g_app;
  while (a.event_count > 0 && link_has_room()) {
    send_status_log(a.events[0].event_id, a.events[0].value);
    memmove(a.events, a.events + 1, (kEventQueue - 1u) * sizeof(PendingEvent));
    --a.event_count;
  }
}

}  // namespace app
}  // namespace hm
