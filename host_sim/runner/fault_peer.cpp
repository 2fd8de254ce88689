// Link fault injection and fault missions (see fault_peer.hpp).
#include "hm/sim/fault_peer.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "hm/app/app.hpp"
#include "hm/sim/peers.hpp"
#include "hm/sim/robot_config.hpp"
#include "hm/sim/run_loop.hpp"
#include "hm/sim/run_outputs.hpp"
#include "hm/sim/runner.hpp"
#include "hm/sim/sim_board.hpp"
#include "hm/sim/sim_error.hpp"
#include "hm/sim/world.hpp"

namespace hm::sim {
namespace {

long rss_kb() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return 0;
  long pages_total = 0, pages_rss = 0;
  const int n = std::fscanf(f, "%ld %ld", &pages_total, &pages_rss);
  std::fclose(f);
  if (n != 2) return 0;
  return pages_rss * (::sysconf(_SC_PAGESIZE) / 1024);
}

nlohmann::ordered_json firmware_counters() {
  const app::AppStatus& st = app::app_status();
  return {{"rx_frames", st.rx_frames},     {"rx_rejected", st.rx_rejected},
          {"tx_frames", st.tx_frames},     {"tx_dropped", st.tx_dropped},
          {"strips_sent", st.strips_sent}, {"strips_dropped", st.strips_dropped},
          {"deltas_sent", st.deltas_sent}, {"loop_overruns", st.loop_overruns},
          {"link_up", st.link_up}};
}

}  // namespace

FaultConfig FaultConfig::uniform(double rate) {
  FaultConfig c;
  c.drop_rate = c.flip_rate = c.dup_rate = c.insert_rate = rate / 4.0;
  return c;
}

bool FaultConfig::any() const {
  return drop_rate > 0.0 || flip_rate > 0.0 || dup_rate > 0.0 || insert_rate > 0.0 ||
         (burst_rate > 0.0 && burst_bytes > 0);
}

int64_t FaultPeer::SeqExt::extend(uint16_t raw) {
  if (!have) {
    have = true;
    high = raw;
    return raw;
  }
  const int16_t diff =
      static_cast<int16_t>(static_cast<uint16_t>(raw - static_cast<uint16_t>(high)));
  const int64_t ext = high + diff;
  if (ext > high) high = ext;
  return ext;
}

FaultPeer::FaultPeer(LinkPeer* inner, FaultConfig up, FaultConfig down, uint64_t seed)
    : inner_(inner), up_cfg_(up), down_cfg_(down), rng_(seed) {}

void FaultPeer::set_faults(const FaultConfig& up, const FaultConfig& down) {
  up_cfg_ = up;
  down_cfg_ = down;
  burst_left_up_ = burst_left_down_ = 0;
}

void FaultPeer::on_firmware_reset() {
  ++boot_;
  sent_ext_ = SeqExt{};
  delivered_ext_ = SeqExt{};
  up_tap_.clean.reset();  // the clean stream restarts with the firmware's delimiter
}

void FaultPeer::corrupt(const FaultConfig& cfg, FaultCounters& c, const uint8_t* data, size_t n,
                        std::vector<uint8_t>& out) {
  c.bytes_in += n;
  const size_t before = out.size();
  uint32_t& burst_left = &c == &up_ ? burst_left_up_ : burst_left_down_;
  if (!cfg.any() && burst_left == 0) {
    out.insert(out.end(), data, data + n);
    c.bytes_out += n;
    return;
  }
  auto chance = [this](double p) { return p > 0.0 && rng_.bernoulli(p); };
  auto random_byte = [this]() { return static_cast<uint8_t>(rng_.next_u64() & 0xFFu); };
  for (size_t i = 0; i < n; ++i) {
    uint8_t b = data[i];
    if (burst_left == 0 && cfg.burst_bytes > 0 && chance(cfg.burst_rate)) {
      ++c.bursts;
      burst_left = cfg.burst_bytes;
    }
    if (burst_left > 0) {
      --burst_left;
      ++c.burst_bytes;
      out.push_back(random_byte());
      continue;
    }
    if (chance(cfg.insert_rate)) {
      ++c.inserted;
      out.push_back(random_byte());
    }
    if (chance(cfg.drop_rate)) {
      ++c.dropped;
      continue;
    }
    if (chance(cfg.flip_rate)) {
      ++c.flipped;
      b = static_cast<uint8_t>(b ^ (1u << (rng_.next_u64() & 7u)));
    }
    out.push_back(b);
    if (chance(cfg.dup_rate)) {
      ++c.duplicated;
      out.push_back(b);
    }
  }
  c.bytes_out += out.size() - before;
}

void FaultPeer::watch_clean(Tap& t, StreamWatch& w, const uint8_t* data, size_t n, bool strips) {
  for (size_t i = 0; i < n; ++i) {
    proto::Frame f;
    if (t.clean.push(data[i], &f) != Status::Ok) continue;
    ++w.frames_sent;
    if (strips && f.type == proto::MsgType::GridStrip) {
      proto::GridStrip s;
      if (proto::decode_message(f, &s) == Status::Ok)
        strips_sent_.insert({boot_, sent_ext_.extend(s.strip_seq)});
    }
  }
}

void FaultPeer::watch_dirty(Tap& t, StreamWatch& w, const uint8_t* data, size_t n, double now_s,
                            bool strips) {
  for (size_t i = 0; i < n; ++i) {
    proto::Frame f;
    const Status s = t.dirty.push(data[i], &f);
    if (s == Status::Empty) continue;
    if (s != Status::Ok) {
      ++w.frames_rejected;
      if (t.rejected_run == 0) t.run_start_s = now_s;
      ++t.rejected_run;
      continue;
    }
    ++w.frames_delivered;
    if (t.rejected_run > 0) {
      ++w.garbage_runs;
      if (t.rejected_run > w.max_rejected_run) w.max_rejected_run = t.rejected_run;
      const double dt = now_s - t.run_start_s;
      w.resync_s_sum += dt;
      if (dt > w.resync_s_max) w.resync_s_max = dt;
      t.rejected_run = 0;
    }
    if (strips && f.type == proto::MsgType::GridStrip) {
      proto::GridStrip g;
      if (proto::decode_message(f, &g) == Status::Ok)
        strips_delivered_.insert({boot_, delivered_ext_.extend(g.strip_seq)});
    }
  }
}

void FaultPeer::from_firmware(const uint8_t* data, size_t n, double now_s) {
  watch_clean(up_tap_, up_watch_, data, n, true);
  scratch_.clear();
  corrupt(up_cfg_, up_, data, n, scratch_);
  watch_dirty(up_tap_, up_watch_, scratch_.data(), scratch_.size(), now_s, true);
  if (inner_ != nullptr) inner_->from_firmware(scratch_.data(), scratch_.size(), now_s);
}

void FaultPeer::to_firmware(double now_s, std::vector<uint8_t>& out) {
  std::vector<uint8_t> clean;
  if (inner_ != nullptr) inner_->to_firmware(now_s, clean);
  if (clean.empty()) return;
  watch_clean(down_tap_, down_watch_, clean.data(), clean.size(), false);
  const size_t before = out.size();
  corrupt(down_cfg_, down_, clean.data(), clean.size(), out);
  watch_dirty(down_tap_, down_watch_, out.data() + before, out.size() - before, now_s, false);
}

std::vector<std::pair<uint32_t, int64_t>> FaultPeer::strips_never_delivered() const {
  std::vector<std::pair<uint32_t, int64_t>> out;
  for (const auto& s : strips_sent_) {
    if (strips_delivered_.count(s) == 0) out.push_back(s);
  }
  return out;
}

std::vector<std::pair<uint32_t, int64_t>> FaultPeer::strips_never_sent() const {
  std::vector<std::pair<uint32_t, int64_t>> out;
  std::map<uint32_t, int64_t> high;
  for (const auto& s : strips_sent_) high[s.first] = std::max(high[s.first], s.second);
  for (const auto& [boot, h] : high) {
    for (int64_t k = 0; k <= h; ++k) {
      if (strips_sent_.count({boot, k}) == 0) out.push_back({boot, k});
    }
  }
  return out;
}

// ------------------------------------------------------------------ missions

FaultRunResult run_fault_mission(const FaultMission& m) {
  const World world = load_world(m.world_path);
  if (!world.start()) throw SimError(m.world_path, "the world has no start pose (key 'start')");
  RobotConfig robot = load_robot(m.robot);
  adapt_drive_to_firmware(robot);
  const mapping::TruthGrid truth = truth_in_map_frame(world, *world.start());

  link::BridgeConfig bc;
  bc.explore = "frontier";
  bc.map.resolution_m = firmware_geometry().cell_mm / 1000.0;
  bc.stats_log_period_s = 0.0;
  bc.pose_correction_hz = 2.0;

  RunnerOptions ro;
  ro.seed = m.seed;
  ro.record = false;
  Runner r(world, robot, ro);
  if (!robot.ground_sensors.empty()) r.set_landmarks_from_world();

  auto bridge = std::make_unique<BridgePeer>(bc);
  FaultPeer fp(bridge.get(), m.up, m.down, Rng(m.seed).stream(0xFA17u).next_u64());
  r.set_peer(&fp);
  r.set_imu_sink([&](const ImuRecord& rec) { bridge->push_imu(rec); });

  FaultRunResult res;
  std::vector<double> resets = m.reset_at_s, restarts = m.bridge_restart_at_s;
  std::sort(resets.begin(), resets.end());
  std::sort(restarts.begin(), restarts.end());
  size_t next_reset = 0, next_restart = 0;
  bool faults_on = true;
  const double faults_end_s = m.sim_s - m.settle_s;
  double next_sample_s = m.sample_period_s > 0.0 ? 0.0 : -1.0;
  uint64_t hellos_before = 0, applied_before = 0;
  uint32_t overruns_before = 0;
  auto sample = [&](double t) {
    MemorySample s;
    s.t_s = t;
    s.rss_kb = rss_kb();
    const link::BridgeCore& core = bridge->core();
    s.bridge_trajectory = core.trajectory().size();
    s.map_cells = static_cast<int64_t>(core.map().width()) * core.map().height();
    s.coverage = mapping::score_map(core.map(), truth, mapping::Point2{0.0, 0.0}).coverage;
    s.strips_applied = core.stats().strips_applied;
    s.board_triggers = SimBoard::instance().triggers().size();
    res.samples.push_back(s);
  };

  LoopOptions lo;
  lo.max_sim_s = m.sim_s;
  lo.trajectory_period_s = m.trajectory_period_s;
  LoopHooks hooks;
  hooks.after_step = [&] {
    const double t = r.now_s();
    if (faults_on && t >= faults_end_s) {
      fp.set_faults(FaultConfig{}, FaultConfig{});
      faults_on = false;
    }
    if (next_reset < resets.size() && t >= resets[next_reset]) {
      ++next_reset;
      overruns_before += app::app_status().loop_overruns;
      r.reset_firmware(m.reset_watchdog);
      fp.on_firmware_reset();
    }
    if (next_restart < restarts.size() && t >= restarts[next_restart]) {
      ++next_restart;
      hellos_before += bridge->core().stats().hellos;
      applied_before += bridge->core().stats().strips_applied;
      auto fresh = std::make_unique<BridgePeer>(bc);
      fp.set_inner(fresh.get());
      bridge = std::move(fresh);
      ++res.bridges;
    }
    if (next_sample_s >= 0.0 && t >= next_sample_s) {
      sample(t);
      next_sample_s += m.sample_period_s;
    }
  };
  const LoopResult loop = run_loop(r, lo, hooks);
  res.wall_s = loop.wall_s;
  if (m.sample_period_s > 0.0) sample(r.now_s());

  const link::BridgeCore& core = bridge->core();
  res.stop_reason = stop_reason_name(loop.reason);
  res.sim_s = r.now_s();
  res.exploration_done = core.exploration_done();
  const mapping::AccuracyResult a =
      mapping::score_map(core.map(), truth, mapping::Point2{0.0, 0.0});
  res.coverage = a.coverage;
  res.accuracy = a.accuracy;
  res.up = fp.up();
  res.down = fp.down();
  res.up_watch = fp.up_watch();
  res.down_watch = fp.down_watch();
  res.strips_sent = fp.strips_sent().size();
  res.strips_delivered = fp.strips_delivered().size();
  res.strips_never_delivered = fp.strips_never_delivered().size();
  res.unsent = fp.strips_never_sent();
  res.strips_never_sent = res.unsent.size();
  res.bridge = core.report_json();
  res.firmware = firmware_counters();
  res.bridge_hellos_total = hellos_before + core.stats().hellos;
  res.bridge_strips_applied_total = applied_before + core.stats().strips_applied;
  res.loop_overruns = static_cast<uint16_t>(overruns_before + app::app_status().loop_overruns);
  return res;
}

}  // namespace hm::sim

// Rationale
// - The faults act on the bytes of one lockstep step at a time, after the runner's wire-rate
//   model: an inserted or duplicated byte makes the chunk longer than the wire could carry in that
//   step, which only matters for the receiver's buffers (both sides have a frame decoder with a
//   fixed buffer, and the point is that garbage cannot overflow them).
// - One Rng serves both directions in call order; the runner's call order is fixed, so a seed
//   reproduces the faults exactly.
// - The watch decodes the stream twice, before and after the damage, with the same decoder the
//   bridge and the firmware use, so "delivered" means what the receiver could decode; strip
//   numbers are widened per boot as the bridge does (16-bit counter, restarts at each reset).
