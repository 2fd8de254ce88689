// fault-table: one simulated mission per link fault scenario (same world, robot and seed), the
// real firmware and the in-process bridge behind a FaultPeer, printed as a Markdown table against
// the fault-free run: faults injected, frames lost, rejected-frame runs, resync time, strips sent
// and never delivered, map coverage and accuracy (and their change from the fault-free run).
//
// usage: fault-table [--world YAML] [--seed N] [--sim-s S] [--settle-s S] [--json FILE]
// Exit status: 0 when every run finished its simulated time with no strip missing, 1 otherwise,
// 2 on a usage error.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "hm/sim/fault_peer.hpp"
#include "hm/sim/sim_error.hpp"

namespace {

using namespace hm::sim;

struct Scenario {
  std::string name;
  FaultConfig up, down;
  std::vector<double> resets;
  std::vector<double> restarts;
};

uint64_t link_stat(const FaultRunResult& r, const char* key) {
  return r.bridge.at("link").at(key).get<uint64_t>();
}

int usage() {
  std::fprintf(
      stderr,
      "usage: fault-table [--world YAML] [--seed N] [--sim-s S] [--settle-s S] [--json FILE]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string world = std::string(HM_SOURCE_DIR) + "/host_sim/worlds/lab_arena.yaml";
  uint64_t seed = 21;
  double sim_s = 120.0, settle_s = 10.0;
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage();
    const char* v = argv[++i];
    if (a == "--world")
      world = v;
    else if (a == "--seed")
      seed = std::strtoull(v, nullptr, 10);
    else if (a == "--sim-s")
      sim_s = std::atof(v);
    else if (a == "--settle-s")
      settle_s = std::atof(v);
    else if (a == "--json")
      json_path = v;
    else
      return usage();
  }
  if (sim_s <= settle_s + 10.0) return usage();

  std::vector<Scenario> sc;
  sc.push_back({"fault-free", {}, {}, {}, {}});
  for (double rate : {1e-4, 1e-3, 3e-3, 1e-2}) {
    char n[32];
    std::snprintf(n, sizeof(n), "bytes %.0e", rate);
    sc.push_back({n, FaultConfig::uniform(rate), FaultConfig::uniform(rate), {}, {}});
  }
  FaultConfig burst;
  burst.burst_rate = 2e-4;
  burst.burst_bytes = 64;
  FaultConfig burst_down;
  burst_down.burst_rate = 2e-3;
  burst_down.burst_bytes = 32;
  sc.push_back({"bursts 64 B @2e-4 up, 32 B @2e-3 down", burst, burst_down, {}, {}});
  const double mid = 0.4 * sim_s;
  sc.push_back({"reset + 1e-3", FaultConfig::uniform(1e-3), FaultConfig::uniform(1e-3), {mid}, {}});
  sc.push_back(
      {"bridge restart + 1e-3", FaultConfig::uniform(1e-3), FaultConfig::uniform(1e-3), {}, {mid}});

  nlohmann::ordered_json all = nlohmann::ordered_json::array();
  std::vector<FaultRunResult> res;
  bool ok = true;
  for (const Scenario& s : sc) {
    FaultMission m;
    m.world_path = world;
    m.seed = seed;
    m.sim_s = sim_s;
    m.settle_s = settle_s;
    m.up = s.up;
    m.down = s.down;
    m.reset_at_s = s.resets;
    m.bridge_restart_at_s = s.restarts;
    try {
      res.push_back(run_fault_mission(m));
    } catch (const SimError& e) {
      std::fprintf(stderr, "fault-table: %s\n", e.what());
      return 2;
    }
    const FaultRunResult& r = res.back();
    std::fprintf(stderr, "fault-table: %-22s done in %.1f s wall\n", s.name.c_str(), r.wall_s);
    const bool complete =
        r.stop_reason == "max-sim-s" &&
        (s.restarts.empty() ? r.strips_never_delivered == 0 && r.strips_never_sent == 0 &&
                                  link_stat(r, "strips_missing") == 0
                            : true);
    ok = ok && complete;
    all.push_back({{"scenario", s.name},
                   {"stop_reason", r.stop_reason},
                   {"faults_up", r.up.faults()},
                   {"faults_down", r.down.faults()},
                   {"bytes_up", r.up.bytes_in},
                   {"bytes_down", r.down.bytes_in},
                   {"frames_sent_up", r.up_watch.frames_sent},
                   {"frames_lost_up", r.up_watch.frames_lost()},
                   {"frames_sent_down", r.down_watch.frames_sent},
                   {"frames_lost_down", r.down_watch.frames_lost()},
                   {"max_rejected_run_up", r.up_watch.max_rejected_run},
                   {"resync_ms_mean_up", r.up_watch.resync_s_mean() * 1e3},
                   {"resync_ms_max_up", r.up_watch.resync_s_max * 1e3},
                   {"strips_sent", r.strips_sent},
                   {"strips_never_delivered", r.strips_never_delivered},
                   {"strips_never_sent", r.strips_never_sent},
                   {"strips_dropped_by_firmware", r.firmware.at("strips_dropped")},
                   {"coverage", r.coverage},
                   {"accuracy", r.accuracy},
                   {"loop_overruns", r.loop_overruns},
                   {"wall_s", r.wall_s},
                   {"bridge", r.bridge},
                   {"firmware", r.firmware}});
  }

  const FaultRunResult& base = res.front();
  std::printf("world %s, seed %llu, %.0f simulated s (faults off for the last %.0f s)\n\n",
              world.c_str(), static_cast<unsigned long long>(seed), sim_s, settle_s);
  std::printf(
      "| scenario | faults up/down | frames lost up (of sent) | lost down | bridge seq-lost | crc "
      "errs | "
      "max bad run | resync ms mean/max | strips sent / unsent gaps / never recv / bridge missing "
      "| board resets | hellos | "
      "coverage (d) | accuracy (d) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (size_t i = 0; i < res.size(); ++i) {
    const FaultRunResult& r = res[i];
    std::printf(
        "| %s | %llu/%llu | %llu (%llu) | %llu | %llu | %llu | %u | %.1f/%.1f | %zu / %zu / %zu / "
        "%llu | %llu | %llu | "
        "%.3f (%+.3f) | %.3f (%+.3f) |\n",
        sc[i].name.c_str(), static_cast<unsigned long long>(r.up.faults()),
        static_cast<unsigned long long>(r.down.faults()),
        static_cast<unsigned long long>(r.up_watch.frames_lost()),
        static_cast<unsigned long long>(r.up_watch.frames_sent),
        static_cast<unsigned long long>(r.down_watch.frames_lost()),
        static_cast<unsigned long long>(link_stat(r, "frames_lost")),
        static_cast<unsigned long long>(link_stat(r, "crc_errors")), r.up_watch.max_rejected_run,
        r.up_watch.resync_s_mean() * 1e3, r.up_watch.resync_s_max * 1e3, r.strips_sent,
        r.strips_never_sent, r.strips_never_delivered,
        static_cast<unsigned long long>(link_stat(r, "strips_missing")),
        static_cast<unsigned long long>(link_stat(r, "board_resets")),
        static_cast<unsigned long long>(r.bridge_hellos_total), r.coverage,
        r.coverage - base.coverage, r.accuracy, r.accuracy - base.accuracy);
  }
  std::printf(
      "\nframes lost up/down: valid frames in the clean stream minus frames the receiver decoded; "
      "bridge "
      "seq-lost: the bridge's own count from sequence gaps; max bad run: most consecutive rejected "
      "frames "
      "before a good one; resync: first rejected frame to the next good one (1 ms steps); the "
      "bridge-restart "
      "row counts the new bridge only (its map starts empty).\n");
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    f << all.dump(2) << "\n";
  }
  return ok ? 0 : 1;
}
