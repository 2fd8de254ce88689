// Fault missions: a simulated mission with the bridge in-process behind a FaultPeer, optional
// board resets and bridge restarts (see fault_peer.hpp). Built per firmware configuration: it
// reads the firmware's own counters.
#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "hm/app/app.hpp"
#include "hm/sim/fault_peer.hpp"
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
  bool blackout = false;
  hooks.after_step = [&] {
    const double t = r.now_s();
    // Faults until the settle period, and every byte dropped inside a link cut.
    const bool faults_now = t < faults_end_s;
    bool dark = false;
    for (const auto& [from_s, to_s] : m.link_cuts_s) dark = dark || (t >= from_s && t < to_s);
    if (faults_now != faults_on || dark != blackout) {
      FaultConfig up = faults_now ? m.up : FaultConfig{};
      FaultConfig down = faults_now ? m.down : FaultConfig{};
      if (dark) up.drop_rate = down.drop_rate = 1.0;
      fp.set_faults(up, down);
      faults_on = faults_now;
      blackout = dark;
    }
    if (next_reset < resets.size() && t >= resets[next_reset]) {
      ++next_reset;
      overruns_before += app::app_status().loop_overruns;
      for (const auto& st : fp.strips_never_delivered()) {
        // Strips lost at an earlier reset are still undelivered: count each strip once.
        if (std::find(res.in_flight_at_reset.begin(), res.in_flight_at_reset.end(), st) ==
            res.in_flight_at_reset.end())
          res.in_flight_at_reset.push_back(st);
      }
      res.queued_at_reset += app::app_strips_queued();
      r.reset_firmware(m.reset_watchdog);
      // A watchdog reset keeps the strip numbering (RAM kept), a power-on restarts it: the watch
      // knows it from the reset it made, not from the firmware it checks.
      fp.on_firmware_reset(m.reset_watchdog);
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
  const auto never_delivered = fp.strips_never_delivered();
  res.strips_never_delivered = never_delivered.size();
  for (const auto& st : never_delivered) {
    if (std::find(res.in_flight_at_reset.begin(), res.in_flight_at_reset.end(), st) ==
        res.in_flight_at_reset.end())
      ++res.lost_not_in_flight;
  }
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
