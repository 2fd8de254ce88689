// BridgeCore: handshake, fusion, mapping, exploration and the command stream (bridge_core.hpp).
#include "hm/bridge/link/bridge_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <utility>

namespace hm::link {
namespace {

constexpr size_t kMaxRecords = 64;       // pose records kept for scan registration (6 s at 10 Hz)
constexpr size_t kMaxCorrections = 8;    // PoseCorrections awaiting their Ack
constexpr int64_t kStripWindow = 4096;   // strip numbers remembered behind the newest

using geo::bam_of_rad;
using geo::compose;
using geo::kPi;
using geo::mm_of_m;
using geo::rad_of_bam;
using geo::relative;

mapping::Pose2 fw_pose(int32_t x_mm, int32_t y_mm, uint16_t heading_bam) {
  return geo::pose_of_mm_bam(x_mm, y_mm, heading_bam);
}

std::string hex32(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "0x%08x", v);
  return buf;
}

}  // namespace

std::string handshake_refusal(uint16_t protocol_version, uint32_t schema_hash) {
  switch (proto::check_peer(protocol_version, schema_hash)) {
    case proto::PeerCheck::ProtocolVersion:
      return "firmware refused: protocol version " + std::to_string(protocol_version) +
             " differs from the bridge's " + std::to_string(proto::kProtocolVersion);
    case proto::PeerCheck::SchemaHash:
      return "firmware refused: schema hash " + hex32(schema_hash) + " differs from the bridge's " +
             hex32(proto::kSchemaHash);
    case proto::PeerCheck::Ok: break;
  }
  return "";
}

BridgeCore::BridgeCore(BridgeConfig cfg, fusion::ImuSource* imu)
    : cfg_(std::move(cfg)), imu_(imu), map_(cfg_.map), ekf_(cfg_.ekf) {
  if (cfg_.explore != "none") {
    explorer_ = mapping::make_explorer(cfg_.explore);
    if (!explorer_) {
      throw std::invalid_argument("unknown exploration strategy '" + cfg_.explore +
                                  "' (frontier, dfs or none)");
    }
  }
}

BridgeCore::~BridgeCore() = default;

void BridgeCore::log(const std::string& line) const {
  if (cfg_.log) cfg_.log(line);
}

template <typename M>
uint8_t BridgeCore::send(const M& m) {
  uint8_t buf[proto::kMaxWireFrameBytes];
  size_t n = 0;
  const uint8_t seq = encoder_.next_seq();
  if (encoder_.encode(m, buf, sizeof(buf), &n) == Status::Ok) tx_.insert(tx_.end(), buf, buf + n);
  return seq;
}

mapping::Pose2 BridgeCore::fused_pose() const {
  if (!ekf_started_) return mapping::Pose2{};
  return mapping::Pose2{ekf_.x_m(), ekf_.y_m(), ekf_.theta_rad()};
}

// ---------------------------------------------------------------- receive side

void BridgeCore::on_bytes(const uint8_t* data, size_t n, double now_s) {
  last_now_s_ = now_s;
  stats_.bytes_rx += n;
  for (size_t i = 0; i < n; ++i) {
    proto::Frame f;
    if (decoder_.push(data[i], &f) == Status::Ok) on_frame(f, now_s);
  }
  sync_decoder_stats();
}

void BridgeCore::sync_decoder_stats() {
  const auto& c = decoder_.counters();
  stats_.frames_ok = c.frames_ok;
  stats_.crc_errors = c.crc_errors;
  stats_.oversize_frames = c.oversize_frames;
  stats_.framing_errors = c.framing_errors;
  stats_.version_errors = c.version_errors;
  stats_.type_errors = c.type_errors;
  stats_.seq_gaps = c.seq_gaps;
  stats_.frames_lost = c.frames_lost;
  stats_.duplicates = c.duplicates;
  stats_.resyncs = c.resyncs;
}

void BridgeCore::on_transport_reopened(double now_s) {
  decoder_.reset();
  ++stats_.transport_reopens;
  log("link: port reopened, requesting Hello (map and pose kept)");
  linked_ = false;
  next_hello_request_s_ = now_s;
}

void BridgeCore::on_frame(const proto::Frame& f, double now_s) {
  if (f.type == proto::MsgType::Hello) {
    proto::Hello h;
    if (proto::decode_message(f, &h) != Status::Ok) {
      ++stats_.decode_errors;
      return;
    }
    on_hello(h, f.seq, now_s);
    return;
  }
  if (!linked_) {
    ++stats_.frames_ignored;
    return;
  }
  bool ok = true;
  switch (f.type) {
    case proto::MsgType::Telemetry: {
      proto::Telemetry t;
      ok = proto::decode_message(f, &t) == Status::Ok;
      if (ok) on_telemetry(t, now_s);
      break;
    }
    case proto::MsgType::SonarScan: {
      proto::SonarScan s;
      ok = proto::decode_message(f, &s) == Status::Ok;
      if (ok) on_scan(s);
      break;
    }
    case proto::MsgType::GridStrip: {
      proto::GridStrip s;
      ok = proto::decode_message(f, &s) == Status::Ok;
      if (ok) on_strip(s);
      break;
    }
    case proto::MsgType::GridDelta: {
      proto::GridDelta d;
      ok = proto::decode_message(f, &d) == Status::Ok;
      if (ok) on_delta(d);
      break;
    }
    case proto::MsgType::Ack: {
      proto::Ack a;
      ok = proto::decode_message(f, &a) == Status::Ok;
      if (ok) on_ack(a);
      break;
    }
    case proto::MsgType::Pong: {
      proto::Pong p;
      ok = proto::decode_message(f, &p) == Status::Ok;
      if (ok && p.token == ping_token_) {
        ++stats_.pongs;
        stats_.last_rtt_s = now_s - ping_sent_s_;
      }
      break;
    }
    case proto::MsgType::StatusLog: {
      proto::StatusLog s;
      ok = proto::decode_message(f, &s) == Status::Ok;
      if (!ok) break;
      ++stats_.firmware_status_logs;
      switch (static_cast<proto::EventId>(s.event_id)) {
        case proto::EventId::StripDropped:
          ++stats_.strips_dropped_by_firmware;
          log("firmware: strip " + std::to_string(s.value) + " dropped before it was acknowledged");
          break;
        case proto::EventId::AssertFailed:
          log("firmware: reset by assertion " + hex32(static_cast<uint32_t>(s.value)));
          break;
        case proto::EventId::Boot:
          log("firmware: boot, reset cause flags " + hex32(static_cast<uint32_t>(s.value)));
          break;
        default: break;
      }
      break;
    }
    default: ++stats_.frames_ignored; break;
  }
  if (!ok) ++stats_.decode_errors;
}

void BridgeCore::on_hello(const proto::Hello& h, uint8_t seq, double now_s) {
  (void)seq;
  ++stats_.hellos;
  const std::string refusal = handshake_refusal(h.protocol_version, h.schema_hash);
  if (!refusal.empty()) {
    linked_ = false;
    handshake_error_ = refusal;
    ++stats_.handshake_refusals;
    log(refusal);
    next_hello_request_s_ = now_s + cfg_.hello_request_period_s;
    return;
  }
  handshake_error_.clear();
  hello_ = h;
  const std::string board(h.board_name, strnlen(h.board_name, sizeof(h.board_name)));
  log("firmware: board '" + board + "', mcu " + std::to_string(h.mcu_id) + ", grid " +
      std::to_string(h.grid_w_cells) + "x" + std::to_string(h.grid_h_cells) + " cells of " +
      std::to_string(h.cell_mm) + " mm, " + std::to_string(h.sonar_count) + " sonars, build " +
      hex32(h.build_id));
  if (std::lround(cfg_.map.resolution_m * 1000.0) != h.cell_mm) {
    log("warning: firmware cells are " + std::to_string(h.cell_mm) +
        " mm but the map's are " + std::to_string(cfg_.map.resolution_m * 1000.0) +
        " mm: strips and deltas are not merged into the counts layer");
  }
  mounts_ = cfg_.sonar_mounts;
  if (mounts_.empty()) {
    for (uint8_t i = 0; i < h.sonar_count; ++i) {
      const double a = 2.0 * kPi * i / h.sonar_count;
      mounts_.push_back(mapping::SonarMount{cfg_.sonar_ring_m * std::cos(a),
                                            cfg_.sonar_ring_m * std::sin(a),
                                            fusion::wrap_angle_rad(a), cfg_.sonar_half_angle_rad});
    }
  }
  // A Hello on a live link: the board reset (confirmed in on_telemetry when its clock restarts)
  // or it answers our HelloRequest. Either way mode and path are sent again.
  linked_ = true;
  ever_linked_ = true;
  mode_sent_ = false;
  snapshot_requested_ = false;
  next_ping_s_ = now_s;
}

void BridgeCore::board_reset(double now_s) {
  (void)now_s;
  ++stats_.board_resets;
  log("firmware: board reset detected (clock restarted); map and fused pose kept, "
      "re-registering the firmware pose");
  have_baseline_ = false;
  have_clock_ = false;
  records_.clear();
  corrections_.clear();
  strips_missing_pruned_ += strips_missing_.size();
  strips_missing_.clear();
  strips_seen_.clear();
  // The new boot numbers its strips from 0: a first strip k > 0 means 0..k-1 were lost.
  have_strip_seq_ = true;
  strip_high_ = -1;
  mode_sent_ = false;
  reregister_ = true;
  next_correction_s_ = 0.0;
}

void BridgeCore::on_telemetry(const proto::Telemetry& t, double now_s) {
  ++stats_.telemetry;
  const mapping::Pose2 fw = fw_pose(t.x_mm, t.y_mm, t.heading_bam);
  if (have_clock_ && t.time_ms < last_fw_time_ms_) board_reset(now_s);  // even if Hello was lost
  if (!have_clock_) {
    clock_offset_s_ = now_s - t.time_ms / 1000.0;
    have_clock_ = true;
  } else {
    // The offset is the smallest latency seen: a frame queued behind map traffic arrives late,
    // none arrives early. (Both clocks are crystals; their drift is far below the latencies.)
    clock_offset_s_ = std::min(clock_offset_s_, now_s - t.time_ms / 1000.0);
  }
  last_fw_time_ms_ = t.time_ms;
  const double t_s = t.time_ms / 1000.0 + clock_offset_s_;
  if (first_telemetry_s_ < 0.0) first_telemetry_s_ = now_s;

  // The gyro samples of this odometry interval, before the predict: they tell whether the robot
  // turned while its encoders had not yet ticked.
  const GyroWindow gyro = take_gyro_until(t_s, ekf_started_);
  if (!ekf_started_) {
    fusion::Ekf::Vec s0;
    s0 << fw.x_m, fw.y_m, fw.theta_rad, 0.0, 0.0, 0.0;
    fusion::Ekf::Mat p0 = fusion::Ekf::Mat::Zero();
    p0.diagonal() << 1e-6, 1e-6, 1e-6, 1.0, 1.0, 1e-4;
    ekf_.reset(t_s, s0, p0);
    ekf_started_ = true;
  } else if (t_s > ekf_.time_s()) {
    double ds = 0.0;
    double dth = 0.0;
    if (have_baseline_) {
      const double dx = fw.x_m - fw_baseline_.x_m;
      const double dy = fw.y_m - fw_baseline_.y_m;
      dth = fusion::wrap_angle_rad(fw.theta_rad - fw_baseline_.theta_rad);
      const double mid = fw_baseline_.theta_rad + 0.5 * dth;
      ds = dx * std::cos(mid) + dy * std::sin(mid);
    }
    // Encoders are quantised: "no count" means "less than a count", so an interval only counts
    // as at rest (the tiny odometry floor that makes the gyro bias observable) when the wheels
    // did not tick and the gyro, less its estimated bias, shows no turn either.
    const bool wheels_still = ds == 0.0 && dth == 0.0;
    const bool gyro_still =
        gyro.n == 0 || std::fabs(gyro.mean_rad_s - ekf_.gyro_bias_rad_s()) < cfg_.still_gyro_rad_s;
    const bool moving = !(wheels_still && gyro_still);
    fusion::EkfConfig ec = cfg_.ekf;
    if (moving) {
      ec.ds_var_floor_m2 = std::max(ec.ds_var_floor_m2, cfg_.odom_quantum_m * cfg_.odom_quantum_m / 3.0);
      ec.dtheta_var_floor_rad2 =
          std::max(ec.dtheta_var_floor_rad2, cfg_.odom_quantum_rad * cfg_.odom_quantum_rad / 3.0);
    }
    ekf_.set_config(ec);
    ekf_.predict(t_s, ds, dth);
  }
  fw_baseline_ = fw;
  have_baseline_ = true;
  if (gyro.n > 0) {
    if (ekf_.update_gyro(ekf_.time_s(), gyro.mean_rad_s, gyro.var_mean_rad2_s2) ==
        fusion::Outcome::Gated)
      ++stats_.gyro_gated_intervals;
  }

  const mapping::Pose2 fused = fused_pose();
  records_.push_back(PoseRecord{t.time_ms, fw, fused});
  while (records_.size() > kMaxRecords) records_.pop_front();
  // One trajectory point per centimetre or degree of motion: a robot at rest adds nothing.
  bool moved = trajectory_.empty();
  if (!moved) {
    const mapping::Pose2& last = trajectory_.back().fused;
    const double step_m = std::hypot(fused.x_m - last.x_m, fused.y_m - last.y_m);
    moved = step_m >= 0.01 ||
            std::fabs(fusion::wrap_angle_rad(fused.theta_rad - last.theta_rad)) >= kPi / 180.0;
    if (moved) distance_m_ += step_m;
  }
  if (moved) trajectory_.push_back(TrajectoryPoint{t_s, t.time_ms, fw, fused});

  // Pose correction: this telemetry's fused pose, valid at its firmware time.
  const bool due = cfg_.pose_correction_hz > 0.0 && now_s >= next_correction_s_;
  if (reregister_ || due) {
    proto::PoseCorrection c;
    c.time_ms = t.time_ms;
    c.x_mm = mm_of_m(fused.x_m);
    c.y_mm = mm_of_m(fused.y_m);
    c.heading_bam = bam_of_rad(fused.theta_rad);
    const uint8_t seq = send(c);
    corrections_.push_back(PendingCorrection{seq, c.x_mm / 1000.0 - t.x_mm / 1000.0,
                                             c.y_mm / 1000.0 - t.y_mm / 1000.0,
                                             fusion::wrap_angle_rad(rad_of_bam(c.heading_bam) -
                                                                    rad_of_bam(t.heading_bam))});
    while (corrections_.size() > kMaxCorrections) corrections_.pop_front();
    ++stats_.pose_corrections_sent;
    reregister_ = false;
    if (cfg_.pose_correction_hz > 0.0) next_correction_s_ = now_s + 1.0 / cfg_.pose_correction_hz;
  }
}

BridgeCore::GyroWindow BridgeCore::take_gyro_until(double t_s, bool integrate) {
  // The motion model sets omega to the odometry interval's average rate, so the gyro is fused as
  // one measurement per interval: its rate integrated over exactly (filter time, t_s] (trapezoids
  // between samples, the last sample held to t_s) divided by the interval, with the variance of
  // a mean of the samples. Fusing each 200 Hz sample against that average would gate every
  // sample taken while the robot accelerates; a plain mean of the samples that fall in the window
  // is off by a sample's worth of turn whenever the window holds one sample more or less, and
  // those errors add up to tenths of a radian over a run. !integrate: only drops them.
  GyroWindow w;
  if (imu_ == nullptr) return w;
  const double start_s = ekf_.time_s();
  double integral_rad = 0.0;
  double sum_var = 0.0;
  for (;;) {
    fusion::ImuSample s;
    if (have_imu_pending_) {
      s = imu_pending_;
      have_imu_pending_ = false;
    } else {
      const Status st = imu_->next(s);
      if (st == Status::Empty) break;
      if (st != Status::Ok) {
        log("imu: " + imu_->last_error() + " (IMU disabled)");
        imu_ = nullptr;
        break;
      }
    }
    if (s.time_s > t_s) {
      imu_pending_ = s;
      have_imu_pending_ = true;
      break;
    }
    ++stats_.imu_samples;
    if (integrate && have_gyro_prev_ && s.time_s > gyro_prev_.time_s) {
      // Trapezoid from the previous sample, clipped to the window's start.
      const double a_s = std::max(gyro_prev_.time_s, start_s);
      if (s.time_s > a_s) {
        const double span = s.time_s - gyro_prev_.time_s;
        const double rate_a = gyro_prev_.gyro_z_rad_s +
                              (s.gyro_z_rad_s - gyro_prev_.gyro_z_rad_s) * (a_s - gyro_prev_.time_s) / span;
        integral_rad += 0.5 * (rate_a + s.gyro_z_rad_s) * (s.time_s - a_s);
      }
      sum_var += s.gyro_var_rad2_s2 > 0.0 ? s.gyro_var_rad2_s2 : cfg_.gyro_var_rad2_s2;
      ++w.n;
    }
    gyro_prev_ = s;
    have_gyro_prev_ = true;
  }
  if (w.n > 0 && t_s > start_s) {
    // Hold the last sample to the end of the window (at most one sample period).
    const double a_s = std::max(gyro_prev_.time_s, start_s);
    if (t_s > a_s) integral_rad += gyro_prev_.gyro_z_rad_s * (t_s - a_s);
    w.mean_rad_s = integral_rad / (t_s - start_s);
    w.var_mean_rad2_s2 = sum_var / (static_cast<double>(w.n) * w.n);
  } else {
    w.n = 0;
  }
  return w;
}

mapping::Pose2 BridgeCore::fused_at(uint32_t fw_time_ms, const mapping::Pose2& fw) const {
  const PoseRecord* best = nullptr;
  for (auto it = records_.rbegin(); it != records_.rend(); ++it) {
    if (best != nullptr && it->fw_time_ms != best->fw_time_ms) break;
    if (it->fw_time_ms > fw_time_ms) continue;
    // Two records share a time when a correction was applied after that telemetry: take the one
    // whose firmware pose is nearer the scan's (the scan's snapshot is before or after it).
    if (best == nullptr || std::hypot(it->fw.x_m - fw.x_m, it->fw.y_m - fw.y_m) <
                               std::hypot(best->fw.x_m - fw.x_m, best->fw.y_m - fw.y_m)) {
      best = &*it;
    }
  }
  if (best == nullptr && !records_.empty()) best = &records_.front();
  if (best == nullptr) return fw;
  return compose(best->fused, relative(best->fw, fw));
}

void BridgeCore::on_scan(const proto::SonarScan& s) {
  ++stats_.sonar_scans;
  const mapping::Pose2 robot = fused_at(s.time_ms, fw_pose(s.x_mm, s.y_mm, s.heading_bam));
  for (uint8_t i = 0; i < s.count && i < proto::SonarScan::kMaxReadings; ++i) {
    const proto::SonarReading& r = s.readings[i];
    if (r.sensor_index >= mounts_.size()) continue;
    const Status st = static_cast<Status>(r.status);
    bool echo = true;
    if (st == Status::NoEcho || st == Status::AboveMaxRange) {
      echo = false;
    } else if (st != Status::Ok) {
      continue;
    }
    map_.integrate_sonar(mapping::make_reading(robot, mounts_[r.sensor_index], r.range_mm / 1000.0, echo));
    ++stats_.sonar_readings_used;
  }
}

void BridgeCore::on_strip(const proto::GridStrip& s) {
  ++stats_.strips_received;
  proto::StripAck ack;
  ack.strip_seq = s.strip_seq;
  send(ack);
  ++stats_.strips_acked;

  int64_t ext = s.strip_seq;
  if (have_strip_seq_) {
    const int16_t diff = static_cast<int16_t>(static_cast<uint16_t>(s.strip_seq - static_cast<uint16_t>(strip_high_)));
    ext = strip_high_ + diff;
  }
  if (strips_seen_.count(ext) != 0) {
    ++stats_.strips_duplicate;
    return;
  }
  strips_seen_.insert(ext);
  if (!have_strip_seq_ || ext > strip_high_) {
    if (have_strip_seq_ && ext > strip_high_ + 1) {
      ++stats_.strip_seq_gaps;
      for (int64_t k = strip_high_ + 1; k < ext; ++k) {
        if (ext - k > kStripWindow) {
          ++strips_missing_pruned_;
        } else {
          strips_missing_.insert(k);
        }
      }
    }
    strip_high_ = ext;
    have_strip_seq_ = true;
  } else {
    strips_missing_.erase(ext);
  }
  while (!strips_seen_.empty() && *strips_seen_.begin() < strip_high_ - kStripWindow) {
    strips_seen_.erase(strips_seen_.begin());
  }
  while (!strips_missing_.empty() && *strips_missing_.begin() < strip_high_ - kStripWindow) {
    strips_missing_.erase(strips_missing_.begin());
    ++strips_missing_pruned_;
  }
  stats_.strips_missing = strips_missing_.size() + strips_missing_pruned_;

  if (std::lround(cfg_.map.resolution_m * 1000.0) != hello_.cell_mm) return;
  mapping::CountStrip cs;
  cs.x0 = s.origin_x_cells;
  cs.y0 = s.origin_y_cells;
  cs.axis = s.axis == static_cast<uint8_t>(proto::StripAxis::Column) ? proto::StripAxis::Column
                                                                     : proto::StripAxis::Row;
  cs.codes.resize(s.length_cells);
  for (size_t i = 0; i < s.length_cells; ++i) {
    const uint8_t b = s.cells_packed[i / 2];
    cs.codes[i] = static_cast<uint8_t>((i & 1u) != 0 ? (b >> 4) : (b & 0x0Fu));
  }
  map_.apply_strip(cs);
  ++stats_.strips_applied;
}

void BridgeCore::on_delta(const proto::GridDelta& d) {
  ++stats_.grid_deltas;
  if (hello_.grid_w_cells == 0 || std::lround(cfg_.map.resolution_m * 1000.0) != hello_.cell_mm) return;
  for (uint8_t i = 0; i < d.count && i < proto::GridDelta::kMaxCells; ++i) {
    const proto::CellValue& c = d.cells[i];
    if (c.value == 0) continue;  // "never observed" (a re-entered area) never erases the map
    map_.set_count_code(mapping::Cell{d.origin_x_cells + c.cell_index % hello_.grid_w_cells,
                                      d.origin_y_cells + c.cell_index / hello_.grid_w_cells},
                        c.value);
  }
}

void BridgeCore::on_ack(const proto::Ack& a) {
  const Status result = static_cast<Status>(a.result);
  if (a.acked_type == static_cast<uint8_t>(proto::MsgType::PoseCorrection)) {
    for (auto it = corrections_.begin(); it != corrections_.end(); ++it) {
      if (it->seq != a.acked_seq) continue;
      if (result == Status::Ok) {
        ++stats_.pose_corrections_applied;
        // From now on the firmware reports poses shifted by this correction.
        fw_baseline_.x_m += it->dx_m;
        fw_baseline_.y_m += it->dy_m;
        fw_baseline_.theta_rad = fusion::wrap_angle_rad(fw_baseline_.theta_rad + it->dtheta_rad);
        if (!records_.empty()) {
          PoseRecord r = records_.back();
          r.fw.x_m += it->dx_m;
          r.fw.y_m += it->dy_m;
          r.fw.theta_rad = fusion::wrap_angle_rad(r.fw.theta_rad + it->dtheta_rad);
          records_.push_back(r);
        }
      } else {
        ++stats_.pose_corrections_rejected;
      }
      corrections_.erase(it);
      return;
    }
    return;
  }
  if (result == Status::Ok) return;
  ++stats_.commands_rejected;
  if (a.acked_type == static_cast<uint8_t>(proto::MsgType::Waypoints) && result == Status::Full &&
      cfg_.max_waypoints > 1) {
    cfg_.max_waypoints /= 2;
    log("firmware: waypoint list full, sending at most " + std::to_string(cfg_.max_waypoints));
    if (waypoints_.size() > cfg_.max_waypoints) waypoints_.resize(cfg_.max_waypoints);
    send_waypoints();
    return;
  }
  log("firmware rejected " + std::string(proto::msg_type_name(static_cast<proto::MsgType>(a.acked_type))) +
      " (seq " + std::to_string(a.acked_seq) + "): status " + std::to_string(a.result));
}

// ---------------------------------------------------------------- send side

void BridgeCore::send_mode(uint8_t mode) {
  proto::Mode m;
  m.mode = mode;
  send(m);
  mode_ = mode;
  mode_sent_ = true;
}

void BridgeCore::send_waypoints() {
  // [explore] one waypoint with a final heading: a Goal, so the firmware turns to it on arrival
  // (a turn in place when the point is where the robot stands).
  if (goal_has_heading_ && waypoints_.size() == 1) {
    proto::Goal g{};
    g.x_mm = mm_of_m(waypoints_[0].x_m);
    g.y_mm = mm_of_m(waypoints_[0].y_m);
    g.heading_bam = bam_of_rad(goal_heading_rad_);
    g.flags = proto::kGoalHasHeading;
    send(g);
    ++stats_.waypoint_messages;
    return;
  }
  proto::Waypoints w{};
  w.flags = 0;  // replace
  const size_t n = std::min(waypoints_.size(), std::min(cfg_.max_waypoints, proto::Waypoints::kMaxPoints));
  w.count = static_cast<uint8_t>(n);
  for (size_t i = 0; i < n; ++i) {
    w.points[i] = proto::Waypoint{mm_of_m(waypoints_[i].x_m), mm_of_m(waypoints_[i].y_m)};
  }
  send(w);
  ++stats_.waypoint_messages;
}

void BridgeCore::plan(double now_s) {
  next_plan_s_ = now_s + cfg_.plan_period_s;
  ++stats_.plans;
  const mapping::ExploreStep step = explorer_->step(map_, fused_pose());
  if (step.done) {
    done_ = true;
    done_reason_ = step.reason.empty() ? "nothing left to explore" : step.reason;
    log("exploration done (" + explorer_->name() + "): " + done_reason_);
    waypoints_.clear();
    goal_has_heading_ = false;  // [explore]
    send_waypoints();
    send_mode(static_cast<uint8_t>(proto::RobotMode::Idle));
    return;
  }
  std::vector<mapping::Point2> next = step.waypoints;
  if (next.empty()) next.push_back(step.waypoint);
  if (next.size() > cfg_.max_waypoints) next.resize(cfg_.max_waypoints);
  // [explore] a changed final heading (beyond 0.1 rad) is a changed command too.
  const bool heading = step.has_final_heading && next.size() == 1;
  bool changed = next.size() != waypoints_.size() || heading != goal_has_heading_ ||
                 (heading && std::abs(fusion::wrap_angle_rad(step.final_heading_rad - goal_heading_rad_)) > 0.1);
  const double tol_m = 0.5 * cfg_.map.resolution_m;
  for (size_t i = 0; !changed && i < next.size(); ++i) {
    changed = std::hypot(next[i].x_m - waypoints_[i].x_m, next[i].y_m - waypoints_[i].y_m) > tol_m;
  }
  if (changed) {
    waypoints_ = next;
    goal_has_heading_ = heading;                  // [explore]
    goal_heading_rad_ = step.final_heading_rad;   // [explore]
    send_waypoints();
  }
}

void BridgeCore::poll(double now_s, std::vector<uint8_t>& tx_out) {
  last_now_s_ = now_s;
  if (!linked_ && now_s >= next_hello_request_s_) {
    proto::HelloRequest r;
    r.protocol_version = proto::kProtocolVersion;
    r.schema_hash = proto::kSchemaHash;
    send(r);
    next_hello_request_s_ = now_s + cfg_.hello_request_period_s;
  }
  if (linked_) {
    if (!snapshot_requested_) {
      proto::MapSnapshotRequest m;
      m.flags = 0;
      send(m);
      snapshot_requested_ = true;
    }
    if (!mode_sent_) {
      const proto::RobotMode mode = done_ ? proto::RobotMode::Idle
                                    : explorer_ ? proto::RobotMode::Goal
                                                : proto::RobotMode::Explore;
      send_mode(static_cast<uint8_t>(mode));
      if (!waypoints_.empty()) send_waypoints();
    }
    if (now_s >= next_ping_s_) {
      proto::Ping p;
      p.token = ++ping_token_;
      send(p);
      ping_sent_s_ = now_s;
      ++stats_.pings_sent;
      next_ping_s_ = now_s + cfg_.ping_period_s;
    }
    if (explorer_ && !done_ && ekf_started_ && first_telemetry_s_ >= 0.0 &&
        now_s - first_telemetry_s_ >= cfg_.explore_warmup_s && now_s >= next_plan_s_) {
      plan(now_s);
    }
  }
  if (cfg_.stats_log_period_s > 0.0 && now_s >= next_stats_s_) {
    if (next_stats_s_ > 0.0) log(stats_line());
    next_stats_s_ = now_s + cfg_.stats_log_period_s;
  }
  stats_.bytes_tx += tx_.size();
  tx_out.insert(tx_out.end(), tx_.begin(), tx_.end());
  tx_.clear();
}

// ---------------------------------------------------------------- reporting

std::string BridgeCore::stats_line() const {
  const mapping::Pose2 p = fused_pose();
  char buf[400];
  std::snprintf(buf, sizeof(buf),
                "link: rx %llu B, tx %llu B, frames %llu, crc %llu, lost %llu (%llu gaps), "
                "resyncs %llu; strips %llu applied, %llu dup, %llu missing; pose (%.2f, %.2f) m "
                "%.0f deg, %.2f m driven; rtt %.0f ms",
                static_cast<unsigned long long>(stats_.bytes_rx),
                static_cast<unsigned long long>(stats_.bytes_tx),
                static_cast<unsigned long long>(stats_.frames_ok),
                static_cast<unsigned long long>(stats_.crc_errors),
                static_cast<unsigned long long>(stats_.frames_lost),
                static_cast<unsigned long long>(stats_.seq_gaps),
                static_cast<unsigned long long>(stats_.resyncs),
                static_cast<unsigned long long>(stats_.strips_applied),
                static_cast<unsigned long long>(stats_.strips_duplicate),
                static_cast<unsigned long long>(stats_.strips_missing), p.x_m, p.y_m,
                p.theta_rad * 180.0 / kPi, distance_m_, stats_.last_rtt_s * 1000.0);
  return buf;
}

nlohmann::ordered_json BridgeCore::report_json() const {
  nlohmann::ordered_json j;
  const LinkStats& s = stats_;
  j["linked"] = linked_;
  j["handshake_error"] = handshake_error_;
  j["firmware"] = {
      {"board", std::string(hello_.board_name, strnlen(hello_.board_name, sizeof(hello_.board_name)))},
      {"mcu_id", hello_.mcu_id},
      {"build_id", hex32(hello_.build_id)},
      {"grid_w_cells", hello_.grid_w_cells},
      {"grid_h_cells", hello_.grid_h_cells},
      {"cell_mm", hello_.cell_mm},
      {"sonar_count", hello_.sonar_count}};
  j["explore"] = cfg_.explore;
  j["exploration_done"] = done_;
  j["exploration_reason"] = done_reason_;
  // [explore] the explorer's account: frontiers left and why, recoveries.
  if (explorer_ && explorer_->summary() != nullptr) j["exploration"] = mapping::summary_json(*explorer_->summary());
  j["distance_m"] = distance_m_;
  const mapping::Pose2 p = fused_pose();
  j["fused_pose"] = {p.x_m, p.y_m, p.theta_rad};
  j["link"] = {{"bytes_rx", s.bytes_rx},
               {"bytes_tx", s.bytes_tx},
               {"frames_ok", s.frames_ok},
               {"crc_errors", s.crc_errors},
               {"oversize_frames", s.oversize_frames},
               {"framing_errors", s.framing_errors},
               {"version_errors", s.version_errors},
               {"type_errors", s.type_errors},
               {"seq_gaps", s.seq_gaps},
               {"frames_lost", s.frames_lost},
               {"duplicates", s.duplicates},
               {"resyncs", s.resyncs},
               {"decode_errors", s.decode_errors},
               {"frames_ignored", s.frames_ignored},
               {"hellos", s.hellos},
               {"handshake_refusals", s.handshake_refusals},
               {"board_resets", s.board_resets},
               {"transport_reopens", s.transport_reopens},
               {"telemetry", s.telemetry},
               {"sonar_scans", s.sonar_scans},
               {"sonar_readings_used", s.sonar_readings_used},
               {"grid_deltas", s.grid_deltas},
               {"strips_received", s.strips_received},
               {"strips_applied", s.strips_applied},
               {"strips_duplicate", s.strips_duplicate},
               {"strips_acked", s.strips_acked},
               {"strip_seq_gaps", s.strip_seq_gaps},
               {"strips_missing", s.strips_missing},
               {"strips_dropped_by_firmware", s.strips_dropped_by_firmware},
               {"pose_corrections_sent", s.pose_corrections_sent},
               {"pose_corrections_applied", s.pose_corrections_applied},
               {"pose_corrections_rejected", s.pose_corrections_rejected},
               {"commands_rejected", s.commands_rejected},
               {"pings_sent", s.pings_sent},
               {"pongs", s.pongs},
               {"last_rtt_s", s.last_rtt_s},
               {"plans", s.plans},
               {"waypoint_messages", s.waypoint_messages},
               {"imu_samples", s.imu_samples},
               {"gyro_gated_intervals", s.gyro_gated_intervals},
               {"firmware_status_logs", s.firmware_status_logs}};
  const fusion::MeasCounters& g = ekf_.counters(fusion::Meas::Gyro);
  j["ekf"] = {{"gyro_applied", g.applied},
              {"gyro_gated", g.gated},
              {"gyro_stale", g.stale},
              {"gyro_bias_rad_s", ekf_started_ ? ekf_.gyro_bias_rad_s() : 0.0}};
  return j;
}

mapping::IoResult BridgeCore::export_to(const std::string& dir,
                                        const std::vector<mapping::Trajectory>& extra_trajectories,
                                        const nlohmann::ordered_json& extra_report) const {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return mapping::IoResult{false, dir + ": cannot create directory: " + ec.message()};
  std::vector<mapping::Point2> fused;
  std::vector<mapping::Point2> fw;
  for (const TrajectoryPoint& t : trajectory_) {
    fused.push_back(mapping::Point2{t.fused.x_m, t.fused.y_m});
    fw.push_back(mapping::Point2{t.firmware.x_m, t.firmware.y_m});
  }
  std::vector<mapping::Trajectory> trajs = extra_trajectories;
  mapping::Trajectory odo;
  odo.points = fw;
  odo.r = 255;
  odo.g = 140;
  odo.b = 0;
  trajs.push_back(odo);
  trajs.push_back(mapping::estimated_trajectory(fused));
  const auto* fe = dynamic_cast<const mapping::FrontierExplorer*>(explorer_.get());
  mapping::IoResult r = mapping::export_all(map_, dir, trajs, fe != nullptr ? &fe->frontiers() : nullptr);
  if (!r.ok) return r;
  mapping::JsonReport report;
  const nlohmann::ordered_json j = report_json();
  for (auto it = j.begin(); it != j.end(); ++it) report.set(it.key(), it.value());
  if (extra_report.is_object()) {
    for (auto it = extra_report.begin(); it != extra_report.end(); ++it) report.set(it.key(), it.value());
  }
  return report.write(dir + "/report.json");
}

}  // namespace hm::link

// Rationale
// - Odometry comes from the firmware's Telemetry pose, not raw encoder counts: the bridge then
//   needs no wheel geometry, and a pose correction only shifts that pose. The shift is applied to
//   the odometry baseline when the firmware Acks the PoseCorrection (the firmware sends the Ack
//   before any Telemetry that includes the shift, and the link keeps order).
// - Clock: the EKF runs in the caller's clock (now_s), so IMU samples stamped by the caller (the
//   simulator's time, or CLOCK_MONOTONIC for the MPU-9250) fuse directly. The firmware clock is
//   mapped to it by the offset at the first Telemetry of each boot; latency jitter only adds lag,
//   which the EKF bounds (max_lag_s).
// - Scans carry the firmware pose at their start; the fused pose for them is the fused pose of the
//   latest Telemetry at or before that time composed with the firmware's motion since then.
// - Board reset: the firmware restarts at its origin with an empty window and strip counter 0.
//   The first Telemetry after it is re-registered by a PoseCorrection with the kept fused pose,
//   the strip dedupe state starts over (sequence numbers restart), and the map is untouched.
