// handymap-sim's runs (see session.hpp): its own options checked, then a demo, or the native
// firmware (simulated, or replayed from a recorded sensors.csv) through the run pipeline.
#include "hm/sim/session.hpp"

#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>

#include "hm/bridge/live/http_access.hpp"
#include "hm/sim/sim_error.hpp"

namespace hm::sim {
namespace {

constexpr const char* kProgram = "handymap-sim";

/// The options only handymap-sim has (--http, --http-bind, --http-token, --realtime-factor) against
/// the mode and each other. Returns kExitOk
/// or kExitUsage after saying why on @p err.
int check_sim_settings(const SimSettings& s, std::FILE* err) {
  if (s.http_port >= 0 && (s.pty || !s.demo.empty())) {
    std::fprintf(
        err, "handymap-sim: --http shows the in-process bridge's map (sim and replay modes); %s\n",
        s.pty ? "with --pty give handymap-bridge --http instead" : "the demos have no map to show");
    return kExitUsage;
  }
  if (s.http_port < -1 || s.http_port > 65535) {
    std::fprintf(err, "handymap-sim: --http %d: the port must be 0..65535 (0 = any free port)\n",
                 s.http_port);
    return kExitUsage;
  }
  const live::HttpOptions http{s.http_port, !s.http_bind.empty(), s.http_bind,
                               !s.http_token.empty(), s.http_token};
  if (const std::string e = live::check_http_options(http); !e.empty()) {
    std::fprintf(err, "handymap-sim: %s\n", e.c_str());
    return kExitUsage;
  }
  if (s.realtime_factor < 0.0 || !std::isfinite(s.realtime_factor)) {
    std::fprintf(
        err,
        "handymap-sim: --realtime-factor %g: must be a number >= 0 (0 = as fast as possible)\n",
        s.realtime_factor);
    return kExitUsage;
  }
  if (s.realtime_factor > 0.0 && (s.pty || !s.demo.empty())) {
    std::fprintf(err, "handymap-sim: --realtime-factor applies to sim and replay runs (%s)\n",
                 s.pty ? "--pty always runs in real time" : "the demos run unpaced");
    return kExitUsage;
  }
  if (s.demo.empty() && s.replay_path.empty() && s.world_path.empty()) {
    std::fprintf(err, "handymap-sim: --world is required (except with --replay or --demo)\n");
    return kExitUsage;
  }
  return kExitOk;
}

/// A recorded header value ("" when absent).
std::string meta(const SensorLog& log, const char* key) {
  const auto it = log.meta.find(key);
  return it == log.meta.end() ? std::string() : it->second;
}

/// A replay's plan: explorer, cell size, world and link faults as recorded (the world only when
/// the recorded file still exists and none was given).
void plan_replay(const SensorLog& log, RunPlan& plan) {
  if (!meta(log, "explore").empty()) plan.explore = meta(log, "explore");
  if (!meta(log, "cell_mm").empty()) plan.cell_mm = std::stoi(meta(log, "cell_mm"));
  if (!meta(log, "sonar_noise_frac").empty())
    plan.sonar_noise_frac = std::stod(meta(log, "sonar_noise_frac"));
  const std::string world = meta(log, "world");
  if (plan.world_path.empty() && !world.empty() && std::filesystem::exists(world))
    plan.world_path = world;
  plan.robot_name = meta(log, "robot");
  plan.seed = meta(log, "seed");
  if (!meta(log, "link_faults").empty()) {
    plan.link_fault_rate = std::stod(meta(log, "link_faults"));
    plan.fault_seed = plan.seed.empty() ? 0 : std::stoull(plan.seed);
  }
}

}  // namespace

int run_sim_main(const SimSettings& s, std::FILE* out, std::FILE* err) {
  clear_stop_request();
  if (const int rc = check_sim_settings(s, err); rc != kExitOk) return rc;
  if (!s.demo.empty()) {
    try {
      return run_demo(s, out, err);
    } catch (const std::exception& e) {
      std::fprintf(err, "handymap-sim: %s\n", e.what());
      return kExitRuntime;
    }
  }
  const bool replay = !s.replay_path.empty();
  RunPlan plan;
  plan.program = kProgram;
  plan.mode = replay ? "replay" : s.pty ? "pty" : "sim";
  plan.replay = replay;
  plan.world_path = s.world_path;
  plan.explore = s.explore;
  plan.cell_mm = s.cell_mm > 0 ? s.cell_mm : firmware_geometry().cell_mm;
  plan.link_fault_rate = s.link_fault_rate;
  plan.fault_seed = s.seed;
  std::optional<SensorLog> log;
  if (replay) {
    try {
      log = read_sensor_log(s.replay_path);
    } catch (const SimError& e) {
      std::fprintf(err, "handymap-sim: %s\n", e.what());
      return kExitRuntime;
    }
    plan_replay(*log, plan);
  }
  std::optional<World> world;
  if (!plan.world_path.empty()) {
    if (const int rc = load_world_checked(plan.world_path, kProgram, world, err); rc != kExitOk)
      return rc;
    plan.world = &*world;
  }
  RobotConfig robot;
  if (!replay) {
    std::string note;
    if (const int rc = load_robot_for_firmware(s.robot, kProgram, robot, note, err); rc != kExitOk)
      return rc;
    plan.robot_name = robot.name;
    plan.sonar_noise_frac = robot.sonar.noise_frac;
    plan.seed = std::to_string(s.seed);
    if (!note.empty()) plan.notes.push_back(note);
  }
  RunnerOptions ro;
  ro.seed = s.seed;
  ro.record = !s.out_dir.empty() && !replay;
  std::unique_ptr<Runner> runner;
  try {
    runner = replay ? std::make_unique<Runner>(*log, plan.world, ro)
                    : std::make_unique<Runner>(*world, robot, ro);
  } catch (const SimError& e) {
    std::fprintf(err, "handymap-sim: %s\n", e.what());
    return kExitRuntime;
  }
  if (!replay && !robot.ground_sensors.empty()) runner->set_landmarks_from_world();
  return run_pipeline(s, plan, *runner, out, err);
}

}  // namespace hm::sim
