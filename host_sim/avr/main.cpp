// handymap-avrsim: the AVR firmware image on an emulated ATmega2560 (simavr) in the simulated
// world, its UART connected to the bridge in-process (BridgeCore) or to a pseudo-terminal for the
// real handymap-bridge. Outputs as handymap-sim: report.json, trajectory.csv and, with the bridge,
// the map files; plus the AVR figures (cycles, emulation speed, stack high-water mark).
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "hm/avrsim/avr_mission.hpp"
#include "hm/bridge/mapping/export.hpp"
#include "hm/sim/peers.hpp"
#include "hm/sim/session.hpp"
#include "hm/sim/sim_error.hpp"

namespace {

using hm::avrsim::AvrMission;
using hm::avrsim::FirmwareTraffic;
namespace sim = hm::sim;

volatile std::sig_atomic_t g_stop = 0;

void on_signal(int) { g_stop = 1; }

double wall_now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

struct Settings {
  std::string world_path, elf_path, robot = "thesis", out_dir, pty_link, explore = "frontier";
  uint64_t seed = 1;
  double max_sim_s = 900.0;
  double progress_s = 10.0;
  double settle_s = 1.0;
  bool pty = false;
};

sim::Pose2 firmware_pose(const FirmwareTraffic& t) {
  if (!t.has_telemetry) return sim::Pose2{};
  const auto& m = t.last_telemetry;
  return hm::geo::pose_of_mm_bam(m.x_mm, m.y_mm, m.heading_bam);
}

nlohmann::ordered_json traffic_json(const AvrMission& m) {
  const FirmwareTraffic& t = m.traffic();
  using hm::proto::MsgType;
  auto n = [&](MsgType ty) { return t.by_type[static_cast<uint8_t>(ty)]; };
  nlohmann::ordered_json hello = {
      {"received", t.hellos},
      {"valid", t.hello_valid},
      {"protocol_version", t.hello.protocol_version},
      {"schema_hash", t.hello.schema_hash},
      {"mcu_id", t.hello.mcu_id},
      {"board_name", std::string(t.hello.board_name, strnlen(t.hello.board_name, sizeof(t.hello.board_name)))},
      {"grid_w_cells", t.hello.grid_w_cells},
      {"grid_h_cells", t.hello.grid_h_cells},
      {"cell_mm", t.hello.cell_mm},
      {"sonar_count", t.hello.sonar_count},
      {"reset_cause_flags", t.hello.reset_cause_flags},
      {"last_assert_id", t.hello.last_assert_id}};
  nlohmann::ordered_json frames = {{"total", t.frames},
                                   {"rejected", t.rejected_frames},
                                   {"decode_errors", t.decode_errors},
                                   {"hello", n(MsgType::Hello)},
                                   {"telemetry", n(MsgType::Telemetry)},
                                   {"sonar_scan", n(MsgType::SonarScan)},
                                   {"grid_delta", n(MsgType::GridDelta)},
                                   {"grid_strip", n(MsgType::GridStrip)},
                                   {"status_log", n(MsgType::StatusLog)},
                                   {"ack", n(MsgType::Ack)},
                                   {"pong", n(MsgType::Pong)}};
  const hm::avrsim::PinCounters& p = m.pins();
  nlohmann::ordered_json sonar = {{"triggers", p.triggers},
                                  {"short_triggers", p.short_triggers},
                                  {"busy_triggers", p.busy_triggers},
                                  {"echoes_injected", p.echoes},
                                  {"timeouts_injected", p.timeouts},
                                  {"readings_reported", t.sonar_readings},
                                  {"readings_ok", t.sonar_ok},
                                  {"readings_in_range", t.sonar_in_range},
                                  {"readings_matching_injected", t.sonar_matched},
                                  {"min_range_mm", t.sonar_ok ? t.sonar_min_mm : 0},
                                  {"max_range_mm", t.sonar_max_mm}};
  nlohmann::ordered_json enc = {{"edges_driven", p.encoder_edges},
                                {"true_left_counts", m.robot().body.encoder_count(0)},
                                {"true_right_counts", m.robot().body.encoder_count(1)},
                                {"firmware_left_counts", t.last_telemetry.enc_left_counts},
                                {"firmware_right_counts", t.last_telemetry.enc_right_counts}};
  nlohmann::ordered_json fw = {{"boots", m.boots()},
                               {"watchdog_resets", m.watchdog_resets()},
                               {"cpu_error", m.cpu_error()},
                               {"status_logs", t.status_logs},
                               {"reported_min_free_stack_bytes", t.status_logs ? t.min_free_stack_bytes : 0},
                               {"loop_overruns", t.loop_overruns},
                               {"worst_tick_us", t.worst_tick_us},
                               {"assert_events", t.assert_events}};
  nlohmann::ordered_json stack = {{"ram_bytes", m.ram_bytes()},
                                  {"static_ram_bytes", m.static_ram_bytes()},
                                  {"painted_bytes", m.painted_bytes()},
                                  {"painted", m.stack_painted()},
                                  {"high_water_bytes", m.stack_high_water_bytes()},
                                  {"never_used_bytes", m.painted_bytes() - m.stack_high_water_bytes()}};
  const hm::avrsim::IsrLatency& il = m.isr_latency();
  const double cyc_per_us = 16.0;
  sonar["echo_isr_entries"] = il.echo_isr_entries;
  sonar["echo_isr_latency_mean_us"] =
      il.echo_isr_entries ? static_cast<double>(il.echo_latency_sum_cycles) / static_cast<double>(il.echo_isr_entries) / cyc_per_us : 0.0;
  sonar["echo_isr_latency_max_us"] = static_cast<double>(il.echo_latency_max_cycles) / cyc_per_us;
  sonar["echo_isr_latency_over_100us"] = il.echo_latency_over_100us;
  return {{"hello", hello}, {"frames", frames}, {"sonar", sonar}, {"encoders", enc},
          {"firmware", fw}, {"stack", stack},   {"uart", {{"bytes_up", p.uart_bytes_up}, {"bytes_down", p.uart_bytes_down}}}};
}

int run(const Settings& s) {
  sim::RobotConfig robot;
  std::optional<sim::World> world;
  try {
    world = sim::load_world(s.world_path);
    robot = sim::load_robot(s.robot);
  } catch (const sim::SimError& e) {
    std::fprintf(stderr, "handymap-avrsim: %s\n", e.what());
    return sim::kExitRuntime;
  }
  if (!world->start()) {
    std::fprintf(stderr, "handymap-avrsim: %s: the world has no start pose\n", s.world_path.c_str());
    return sim::kExitRuntime;
  }
  const std::string note = sim::adapt_drive_to_firmware(robot);
  if (!note.empty()) std::fprintf(stderr, "handymap-avrsim: note: %s\n", note.c_str());
  if (!std::filesystem::exists(s.elf_path)) {
    std::fprintf(stderr, "handymap-avrsim: %s: firmware image not found (build the avr-mega2560 preset)\n",
                 s.elf_path.c_str());
    return sim::kExitRuntime;
  }

  hm::avrsim::AvrSimOptions opt;
  opt.elf_path = s.elf_path;
  opt.seed = s.seed;
  std::unique_ptr<AvrMission> mission;
  try {
    mission = std::make_unique<AvrMission>(*world, robot, opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "handymap-avrsim: %s\n", e.what());
    return sim::kExitRuntime;
  }
  AvrMission& m = *mission;

  std::unique_ptr<sim::BridgePeer> bridge;
  std::unique_ptr<sim::PtyPeer> pty;
  const sim::FirmwareGeometry g = sim::firmware_geometry();
  if (s.pty) {
    try {
      pty = std::make_unique<sim::PtyPeer>(s.pty_link);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "handymap-avrsim: pty: %s\n", e.what());
      return sim::kExitRuntime;
    }
    std::fprintf(stderr, "handymap-avrsim: firmware UART on %s%s%s (115200 8N1), paced to real time\n",
                 pty->slave_path().c_str(), s.pty_link.empty() ? "" : ", link ", s.pty_link.c_str());
    m.set_peer(pty.get());
  } else {
    hm::link::BridgeConfig bc;
    bc.explore = s.explore;
    bc.map.resolution_m = g.cell_mm / 1000.0;
    bc.stats_log_period_s = 0.0;
    bc.log = [](const std::string& line) { std::fprintf(stderr, "handymap-avrsim: bridge: %s\n", line.c_str()); };
    try {
      bridge = std::make_unique<sim::BridgePeer>(bc);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "handymap-avrsim: %s\n", e.what());
      return sim::kExitUsage;
    }
    m.set_peer(bridge.get());
    m.set_imu_sink([&](const sim::ImuRecord& r) { bridge->push_imu(r); });
  }
  const hm::mapping::TruthGrid truth = sim::truth_in_map_frame(*world, m.start_world());

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::vector<sim::TrajectorySample> traj;
  double next_traj_s = 0.0, next_progress_s = s.progress_s, done_at_s = -1.0;
  std::string stop_reason = "max-sim-s";
  const double wall0 = wall_now_s();
  while (true) {
    if (!m.step()) {
      stop_reason = "cpu-stopped";
      break;
    }
    const double t = m.now_s();
    if (t >= next_traj_s) {
      next_traj_s += 0.1;
      sim::TrajectorySample ts;
      ts.t_s = t;
      ts.true_world = m.robot().body.pose();
      ts.true_map = m.world_to_map(ts.true_world);
      ts.firmware = firmware_pose(m.traffic());
      if (bridge && !bridge->core().trajectory().empty()) {
        const hm::mapping::Pose2 f = bridge->core().fused_pose();
        ts.estimate = sim::Pose2{f.x_m, f.y_m, f.theta_rad};
        ts.has_estimate = true;
      }
      traj.push_back(ts);
    }
    if (s.progress_s > 0.0 && t >= next_progress_s) {
      next_progress_s += s.progress_s;
      const double w = wall_now_s() - wall0;
      std::fprintf(stderr, "handymap-avrsim: t=%6.1f s sim, %5.2fx real time (%.1f MHz emulated), %6.2f m driven, %llu frames\n",
                   t, w > 0 ? t / w : 0.0, w > 0 ? static_cast<double>(m.cycles()) / w / 1e6 : 0.0,
                   m.robot().body.distance_m(), static_cast<unsigned long long>(m.traffic().frames));
    }
    if (g_stop != 0) {
      stop_reason = "interrupted";
      break;
    }
    if (bridge && bridge->core().exploration_done() && done_at_s < 0.0) done_at_s = t;
    if (done_at_s >= 0.0 && t >= done_at_s + s.settle_s) {
      stop_reason = "done";
      break;
    }
    if (t >= s.max_sim_s - 1e-9) break;
    if (pty) {
      const double ahead_s = wall0 + t - wall_now_s();
      if (ahead_s > 0.002) std::this_thread::sleep_for(std::chrono::duration<double>(ahead_s));
    }
  }
  const double wall_s = wall_now_s() - wall0;

  nlohmann::ordered_json rep;
  rep["mode"] = s.pty ? "avrsim-pty" : "avrsim";
  rep["world"] = s.world_path;
  rep["robot"] = robot.name;
  rep["seed"] = std::to_string(s.seed);
  rep["elf"] = s.elf_path;
  rep["mcu"] = opt.mcu;
  rep["f_cpu_hz"] = opt.f_cpu_hz;
  rep["stop_reason"] = stop_reason;
  rep["sim_time_s"] = m.now_s();
  rep["wall_time_s"] = wall_s;
  rep["speedup"] = wall_s > 0.0 ? m.now_s() / wall_s : 0.0;
  rep["avr_cycles"] = m.cycles();
  rep["emulated_mhz"] = wall_s > 0.0 ? static_cast<double>(m.cycles()) / wall_s / 1e6 : 0.0;
  rep["distance_m"] = m.robot().body.distance_m();
  rep["collisions"] = m.robot().body.collisions();
  if (bridge) {
    const hm::link::BridgeCore& core = bridge->core();
    const hm::mapping::AccuracyResult a = hm::mapping::score_map(core.map(), truth, hm::mapping::Point2{0.0, 0.0});
    rep["explore"] = s.explore;
    rep["cell_mm"] = g.cell_mm;
    rep["exploration_done"] = core.exploration_done();
    rep["exploration_reason"] = core.exploration_reason();
    rep["coverage"] = a.coverage;
    rep["accuracy"] = a.accuracy;
    rep["occupied_recall"] = a.occupied_recall;
    rep["occupied_precision"] = a.occupied_precision;
    rep["walls_as_free"] = a.walls_as_free;
    rep["bridge_linked"] = core.linked();
  }
  rep["avr"] = traffic_json(m);
  if (!note.empty()) rep["notes"] = {note};

  int rc = m.cpu_error().empty() ? sim::kExitOk : sim::kExitRuntime;
  if (!m.cpu_error().empty()) std::fprintf(stderr, "handymap-avrsim: %s\n", m.cpu_error().c_str());
  if (!s.out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(s.out_dir, ec);
    if (ec) {
      std::fprintf(stderr, "handymap-avrsim: %s: cannot create directory: %s\n", s.out_dir.c_str(), ec.message().c_str());
      return sim::kExitRuntime;
    }
    const std::string e = sim::write_trajectory_csv(traj, s.out_dir + "/trajectory.csv");
    if (!e.empty()) {
      std::fprintf(stderr, "handymap-avrsim: %s\n", e.c_str());
      return sim::kExitRuntime;
    }
    hm::mapping::IoResult w;
    if (bridge) {
      std::vector<hm::mapping::Point2> pts;
      for (const sim::TrajectorySample& t : traj) pts.push_back(hm::mapping::Point2{t.true_map.x_m, t.true_map.y_m});
      w = bridge->core().export_to(s.out_dir, {hm::mapping::true_trajectory(std::move(pts))}, rep);
    } else {
      hm::mapping::JsonReport jr;
      for (auto it = rep.begin(); it != rep.end(); ++it) jr.set(it.key(), it.value());
      w = jr.write(s.out_dir + "/report.json");
    }
    if (!w.ok) {
      std::fprintf(stderr, "handymap-avrsim: %s\n", w.error.c_str());
      return sim::kExitRuntime;
    }
  }
  std::printf("%s\n", rep.dump(2).c_str());
  std::printf("\nspeed-up: %.2fx real time (%.1f s simulated in %.1f s wall, %.1f MHz emulated); stack high-water %u B of %u B painted\n",
              wall_s > 0 ? m.now_s() / wall_s : 0.0, m.now_s(), wall_s,
              wall_s > 0 ? static_cast<double>(m.cycles()) / wall_s / 1e6 : 0.0, m.stack_high_water_bytes(),
              m.painted_bytes());
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  Settings s;
  CLI::App app{"handymap-avrsim: the AVR firmware image on an emulated ATmega2560 (simavr) in a simulated world"};
  app.add_option("--world", s.world_path, "world YAML (map_server format with a start pose)")->required();
  app.add_option("--elf", s.elf_path, "firmware image (build/avr-mega2560/mcu/app/handymap-fw.elf)")->required();
  app.add_option("--robot", s.robot, "robot preset or YAML");
  app.add_option("--seed", s.seed, "random seed of the simulated robot");
  app.add_option("--out", s.out_dir, "output directory (report.json, trajectory.csv, map files)");
  app.add_option("--max-sim-s", s.max_sim_s, "stop after this much simulated time, s")->check(CLI::PositiveNumber);
  app.add_option("--explore", s.explore, "in-process bridge explorer: frontier, dfs or none");
  app.add_option("--progress-s", s.progress_s, "progress line period in simulated s (0 = none)");
  app.add_flag("--pty", s.pty, "connect the UART to a pseudo-terminal for handymap-bridge (real-time pacing)");
  app.add_option("--pty-link", s.pty_link, "symlink to create to the pty slave");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : sim::kExitUsage;
  }
  return run(s);
}
