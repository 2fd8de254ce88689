// The run pipeline (see run_pipeline.hpp).
#include "hm/sim/run_pipeline.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <thread>

#include "hm/bridge/live/bridge_hooks.hpp"
#include "hm/bridge/live/http_access.hpp"
#include "hm/bridge/live/live_session.hpp"
#include "hm/bridge/mapping/coverage_probe.hpp"
#include "hm/sim/run_outputs.hpp"
#include "hm/sim/run_report.hpp"
#include "hm/sim/sim_error.hpp"

namespace hm::sim {
namespace {

/// The peers of one run: the bridge in-process or the pty, optionally behind link faults.
struct Peers {
  std::unique_ptr<BridgePeer> bridge;
  std::unique_ptr<PtyPeer> pty;
  std::unique_ptr<FaultPeer> faults;
  LinkPeer* wire = nullptr;  ///< what the target's UART talks to
};

int open_peers(const RunSettings& s, const RunPlan& p, Peers& peers, std::FILE* err) {
  const char* prog = p.program.c_str();
  LinkPeer* inner = nullptr;
  if (s.pty) {
    try {
      peers.pty = std::make_unique<PtyPeer>(s.pty_link);
    } catch (const std::exception& e) {
      std::fprintf(err, "%s: pty: %s\n", prog, e.what());
      return kExitRuntime;
    }
    std::fprintf(err, "%s: firmware UART on %s%s%s (115200 8N1); running in real time\n", prog,
                 peers.pty->slave_path().c_str(), s.pty_link.empty() ? "" : ", link ",
                 s.pty_link.c_str());
    inner = peers.pty.get();
  } else {
    link::BridgeConfig bc;
    bc.explore = p.explore;
    bc.map.resolution_m = p.cell_mm / 1000.0;
    if (p.sonar_noise_frac >= 0.0) bc.map.sonar.range_sigma_frac = p.sonar_noise_frac;
    bc.stats_log_period_s = 0.0;
    bc.pose_correction_hz = s.pose_hz;
    bc.slam.enabled = s.slam;
    if (!s.rest_stops) bc.rest_heading_budget_rad = 0.0;
    const std::string program = p.program;
    bc.log = [err, program](const std::string& line) {
      std::fprintf(err, "%s: bridge: %s\n", program.c_str(), line.c_str());
    };
    try {
      peers.bridge = std::make_unique<BridgePeer>(bc);
    } catch (const std::invalid_argument& e) {
      std::fprintf(err, "%s: %s\n", prog, e.what());
      return kExitUsage;
    }
    inner = peers.bridge.get();
  }
  peers.wire = inner;
  if (p.link_fault_rate > 0.0) {
    const FaultConfig f = FaultConfig::uniform(p.link_fault_rate);
    peers.faults = std::make_unique<FaultPeer>(inner, f, f, p.fault_seed ^ 0x5EEDFA17u);
    peers.wire = peers.faults.get();
  }
  return kExitOk;
}

/// A fault run records its fault rate (and the target its seed), so that a replay injects the same
/// faults; a bridge run records the bridge's explorer and cell size.
void record_run_meta(const RunPlan& p, FirmwareTarget& t) {
  t.set_run_meta("explore", p.explore);
  t.set_run_meta("cell_mm", std::to_string(p.cell_mm));
  if (p.sonar_noise_frac >= 0.0) {
    char frac[32];
    std::snprintf(frac, sizeof(frac), "%.17g", p.sonar_noise_frac);
    t.set_run_meta("sonar_noise_frac", frac);
  }
  if (p.link_fault_rate > 0.0) {
    char rate[32];
    std::snprintf(rate, sizeof(rate), "%.17g", p.link_fault_rate);
    t.set_run_meta("link_faults", rate);
  }
}

/// Starts the live view on s.http_bind:s.http_port (0 = any free port; a token where one is
/// needed) and prints "<program>: live view at URL" to out. Returns null after printing why to err
/// when it cannot be opened.
std::unique_ptr<live::LiveSession> open_live_view(const RunSettings& s, const char* prog,
                                                  std::FILE* out, std::FILE* err) {
  live::LiveServerConfig cfg;
  cfg.host = s.http_bind.empty() ? live::kDefaultBindAddress : s.http_bind;
  cfg.port = s.http_port;
  cfg.token = s.http_token;
  std::string error;
  std::unique_ptr<live::LiveSession> session = live::start_live_session(cfg, out, prog, &error);
  if (!session) {
    std::fprintf(err, "%s: --http %d: live view: %s\n", prog, s.http_port, error.c_str());
  }
  return session;
}

/// Keeps the live view serving for linger_s wall-clock seconds (negative: until a stop request).
void linger_live_view(const live::LiveSession* live, double linger_s, const char* prog,
                      std::FILE* err) {
  if (live == nullptr || linger_s == 0.0 || stop_requested()) return;
  if (linger_s > 0.0) {
    std::fprintf(err, "%s: run over; the live view at %s stays up for %.0f s (Ctrl-C ends it)\n",
                 prog, live->server.url().c_str(), linger_s);
  } else {
    std::fprintf(err, "%s: run over; the live view at %s stays up until Ctrl-C\n", prog,
                 live->server.url().c_str());
  }
  std::fflush(err);
  const double end_s = wall_now_s() + linger_s;
  while (!stop_requested() && (linger_s < 0.0 || wall_now_s() < end_s)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

/// Says why a failed run failed.
void print_failure(const RunPlan& p, const FirmwareTarget& t, StopReason why, std::FILE* err) {
  const char* prog = p.program.c_str();
  if (why == StopReason::Watchdog) {
    std::fprintf(err, "%s: the firmware's watchdog expired at t=%.3f s (a firmware tick stalled)\n",
                 prog, t.now_s());
  } else if (why == StopReason::ReplayDiverged) {
    std::fprintf(err, "%s: replay diverged: %s\n", prog, t.stop_detail().c_str());
  } else {
    std::fprintf(err, "%s: %s\n", prog, t.stop_detail().c_str());
  }
}

}  // namespace

int load_world_checked(const std::string& arg, const std::string& program,
                       std::optional<World>& world, std::FILE* err) {
  const std::string path = resolve_world_path(arg);
  try {
    world = load_world(path);
  } catch (const SimError& e) {
    std::fprintf(err, "%s: %s\n", program.c_str(), e.what());
    if (path == arg && arg.find(".yaml") == std::string::npos) {
      std::string names;
      for (const std::string& n : suite_world_names()) names += (names.empty() ? "" : ", ") + n;
      std::fprintf(err,
                   "%s: --world takes a map_server YAML path, a suite world (%s) or shared/NAME\n",
                   program.c_str(), names.c_str());
    }
    return kExitRuntime;
  }
  if (!world->start()) {
    std::fprintf(err, "%s: %s: the world has no start pose (key 'start: [x, y, theta]')\n",
                 program.c_str(), path.c_str());
    return kExitRuntime;
  }
  return kExitOk;
}

int run_pipeline(const RunSettings& s, const RunPlan& plan, FirmwareTarget& target, std::FILE* out,
                 std::FILE* err) {
  const char* prog = plan.program.c_str();
  Peers peers;
  if (const int rc = open_peers(s, plan, peers, err); rc != kExitOk) return rc;
  target.set_peer(peers.wire);
  link::BridgeCore* core = peers.bridge ? &peers.bridge->core() : nullptr;
  if (core != nullptr && !plan.replay) record_run_meta(plan, target);
  if (core != nullptr && s.imu)
    target.set_imu_sink([&peers](const ImuRecord& r) { peers.bridge->push_imu(r); });
  std::optional<mapping::TruthGrid> truth;
  if (plan.world != nullptr) truth = truth_in_map_frame(*plan.world, target.frame().origin_world);

  // The live view, opened before the run so that a busy port fails at once.
  std::unique_ptr<live::LiveSession> live;
  if (core != nullptr && s.http_port >= 0) {
    live = open_live_view(s, prog, out, err);
    if (!live) return kExitRuntime;
  }

  LoopOptions lo;
  lo.max_sim_s = plan.replay ? lo.max_sim_s : s.max_sim_s;  // a replay runs to the log's end
  lo.progress_period_s = s.progress_s;
  lo.realtime_factor = s.pty ? 1.0 : s.realtime_factor;
  LoopResult result;
  // Coverage against the truth every kCoverageEveryS simulated seconds: the first times it reaches
  // 90 % and 95 % and a coarse curve (CoverageProbe: cheap enough to sample a long run).
  constexpr double kCoverageEveryS = 5.0;
  CoverageTimes coverage;
  std::optional<mapping::CoverageProbe> probe;
  if (core != nullptr && truth && !plan.replay) {
    probe.emplace(*truth, core->map().resolution_m(), mapping::Point2{0.0, 0.0});
  }
  double next_coverage_s = kCoverageEveryS;
  auto sample_coverage = [&](double now_s) {
    if (!probe || now_s < next_coverage_s) return;
    next_coverage_s += kCoverageEveryS;
    const double c = probe->coverage(core->map());
    if (c >= 0.90 && coverage.time_to_90_s < 0.0) coverage.time_to_90_s = now_s;
    if (c >= 0.95 && coverage.time_to_95_s < 0.0) coverage.time_to_95_s = now_s;
    if (coverage.curve.size() < 1000 && std::fmod(now_s + 1e-6, 30.0) < kCoverageEveryS) {
      coverage.curve.push_back({std::round(now_s), std::round(c * 1000.0) / 1000.0});
    }
  };
  const RunOutcome o{s,
                     plan,
                     target,
                     result,
                     core,
                     peers.pty.get(),
                     peers.faults.get(),
                     truth ? &*truth : nullptr,
                     probe ? &coverage : nullptr};
  // Published from this loop, which owns the BridgeCore (publish_due() limits it to a few copies
  // per wall-clock second; the server threads never touch core), with the simulator's figures;
  // the map is scored against the truth at most once per wall-clock second.
  double next_score_wall_s = 0.0;
  nlohmann::ordered_json scores;
  auto publish_live = [&](bool force) {
    if (!live || (!force && !live->view.publish_due())) return;
    const bool score = force || wall_now_s() >= next_score_wall_s;
    nlohmann::ordered_json figures = live_figures(o, score);
    if (score) {
      next_score_wall_s = wall_now_s() + 1.0;
      scores = figures;
    }
    for (auto it = scores.begin(); it != scores.end(); ++it) {
      if (!figures.contains(it.key())) figures[it.key()] = it.value();
    }
    const Pose2* truth_pose = nullptr;
    Pose2 tp;
    if (const SimRobot* rb = target.robot()) {
      tp = target.frame().to_map(rb->body.pose());
      truth_pose = &tp;
    }
    live::publish_bridge(*live, *core, truth_pose, true, figures, target.now_s());
  };
  LoopHooks hooks;
  double done_at_s = -1.0;
  if (core != nullptr) {
    hooks.estimate = [core](Pose2& p, double& stamp_s) {
      if (core->trajectory().empty()) return false;
      p = core->fused_pose();
      stamp_s = core->fused_time_s();
      return true;
    };
    if (!plan.replay) {
      hooks.done = [&](double now_s) {
        sample_coverage(now_s);
        if (core->exploration_done() && done_at_s < 0.0) done_at_s = now_s;
        return done_at_s >= 0.0 && now_s >= done_at_s + s.settle_s;
      };
    }
    if (live) hooks.after_step = [&] { publish_live(false); };
  }
  hooks.progress = [&](double, double busy_s) {
    const double c = probe && core != nullptr ? probe->coverage(core->map()) : std::nan("");
    std::fprintf(err, "%s\n", progress_line(o, busy_s, c).c_str());
  };
  result = run_loop(target, lo, hooks);
  if (stop_is_failure(result.reason)) {
    print_failure(plan, target, result.reason, err);
    return kExitRuntime;
  }

  if (core != nullptr) core->refine_map();
  const nlohmann::ordered_json rep = build_report(o);
  nlohmann::ordered_json full =
      core != nullptr ? core->report_json() : nlohmann::ordered_json::object();
  for (auto it = rep.begin(); it != rep.end(); ++it) full[it.key()] = it.value();
  if (live) {
    // The final table is the whole report (the run's keys over the bridge's), and the series'
    // last point carries its coverage, accuracy and pose error.
    const SimRobot* rb = target.robot();
    const Pose2 tp = rb != nullptr ? target.frame().to_map(rb->body.pose()) : Pose2{};
    live::publish_bridge(*live, *core, rb != nullptr ? &tp : nullptr, true, rep, target.now_s());
  }
  if (!s.out_dir.empty()) {
    if (const int rc = write_run_outputs(o, rep, err); rc != kExitOk) return rc;
  }
  if (s.print_report) print_run_summary(o, full, out);
  linger_live_view(live.get(), s.http_linger_s, prog, err);
  return kExitOk;
}

}  // namespace hm::sim

// Rationale
// - A failed run (watchdog, replay divergence, CPU stopped) writes nothing: its outputs would look
//   like a finished run's. The message names the failure and the simulated time.
// - Link faults sit between the target and whichever peer the run has, with a seed derived from
//   the run's (or the recorded run's) seed, so a replay of a fault run injects the same faults.
