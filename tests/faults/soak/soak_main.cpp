// Soak: one long simulated mission (default thesis_room, 2 simulated hours, no injected faults)
// with the real firmware and the in-process bridge, checking that
//   - the run lasts its whole simulated time (no firmware hang: the watchdog would stop it),
//   - the firmware's scheduler never overran (AppStatus::loop_overruns == 0),
//   - the link statistics are clean (no CRC, framing or sequence errors, no strip missing),
//   - the bridge's memory does not grow once the map stops growing: from the first memory sample
//     at which the map's size and the strips applied stopped changing, the process's resident set
//     grows by at most --rss-slack-kb and the bridge's trajectory by at most --traj-slack points.
// Prints one line per memory sample (every --sample-min simulated minutes) and a verdict.
//
// usage: hm_faults_soak [--world YAML] [--seed N] [--hours H] [--sample-min M]
//                       [--rss-slack-kb K] [--traj-slack N]
// Exit status: 0 pass, 1 a check failed, 2 usage error or bad world.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "hm/sim/fault_peer.hpp"
#include "hm/sim/sim_board.hpp"
#include "hm/sim/sim_error.hpp"

using namespace hm::sim;

int main(int argc, char** argv) {
  std::string world = std::string(HM_SOURCE_DIR) + "/host_sim/worlds/thesis_room.yaml";
  uint64_t seed = 3;
  double hours = 2.0, sample_min = 10.0;
  long rss_slack_kb = 1024;
  long traj_slack = 50;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "hm_faults_soak: %s needs a value\n", a.c_str());
      return 2;
    }
    const char* v = argv[++i];
    if (a == "--world")
      world = v;
    else if (a == "--seed")
      seed = std::strtoull(v, nullptr, 10);
    else if (a == "--hours")
      hours = std::atof(v);
    else if (a == "--sample-min")
      sample_min = std::atof(v);
    else if (a == "--rss-slack-kb")
      rss_slack_kb = std::atol(v);
    else if (a == "--traj-slack")
      traj_slack = std::atol(v);
    else {
      std::fprintf(stderr, "hm_faults_soak: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (hours <= 0.0 || sample_min <= 0.0) return 2;
  FaultMission m;
  m.world_path = world;
  m.seed = seed;
  m.sim_s = hours * 3600.0;
  m.settle_s = 0.0;
  m.sample_period_s = sample_min * 60.0;
  m.trajectory_period_s = 10.0;
  FaultRunResult r;
  try {
    r = run_fault_mission(m);
  } catch (const SimError& e) {
    std::fprintf(stderr, "hm_faults_soak: %s\n", e.what());
    return 2;
  }
  std::printf("soak: %s, seed %llu, %.0f simulated s in %.1f s wall (stop: %s)\n", world.c_str(),
              static_cast<unsigned long long>(seed), r.sim_s, r.wall_s, r.stop_reason.c_str());
  std::printf("%10s %10s %12s %10s %9s %10s %12s\n", "t_min", "rss_kb", "bridge_traj", "map_cells",
              "coverage", "strips", "board_trig");
  for (const MemorySample& s : r.samples) {
    std::printf("%10.1f %10ld %12zu %10lld %9.3f %10llu %12zu\n", s.t_s / 60.0, s.rss_kb,
                s.bridge_trajectory, static_cast<long long>(s.map_cells), s.coverage,
                static_cast<unsigned long long>(s.strips_applied), s.board_triggers);
  }
  bool ok = true;
  auto check = [&ok](bool c, const std::string& what) {
    std::printf("%s %s\n", c ? "ok  " : "FAIL", what.c_str());
    ok = ok && c;
  };
  check(r.stop_reason == "max-sim-s",
        "ran the whole simulated time (stop reason " + r.stop_reason + ")");
  check(r.sim_s >= m.sim_s - 0.01, "simulated " + std::to_string(r.sim_s) + " s");
  check(r.loop_overruns == 0, "firmware loop_overruns = " + std::to_string(r.loop_overruns));
  const auto& link = r.bridge.at("link");
  for (const char* k :
       {"crc_errors", "framing_errors", "oversize_frames", "version_errors", "type_errors",
        "seq_gaps", "frames_lost", "duplicates", "resyncs", "decode_errors", "handshake_refusals",
        "board_resets", "strips_missing", "strips_dropped_by_firmware"}) {
    check(link.at(k).get<uint64_t>() == 0, std::string("bridge ") + k + " = " + link.at(k).dump());
  }
  check(r.firmware.at("rx_rejected").get<int>() == 0,
        "firmware rx_rejected = " + r.firmware.at("rx_rejected").dump());
  // Not a failure: frames the firmware did not queue because its UART buffer was full (map
  // traffic bursts); strips are retransmitted, telemetry and deltas are not.
  std::printf("note firmware tx_dropped = %s (UART tx buffer full; not counted as a link error)\n",
              r.firmware.at("tx_dropped").dump().c_str());
  check(r.strips_never_delivered == 0 && r.strips_sent == r.bridge_strips_applied_total,
        "strips: " + std::to_string(r.strips_sent) + " sent, " +
            std::to_string(r.bridge_strips_applied_total) + " applied");
  // First sample from which the map (size and strips applied) no longer changed.
  size_t stable = r.samples.size();
  for (size_t i = r.samples.size(); i-- > 0;) {
    const MemorySample& s = r.samples[i];
    const MemorySample& last = r.samples.back();
    if (s.map_cells != last.map_cells || s.strips_applied != last.strips_applied) break;
    stable = i;
  }
  const bool enough = stable + 2 < r.samples.size();
  check(enough, "the map stopped growing early enough to watch memory (from t = " +
                    (stable < r.samples.size() ? std::to_string(r.samples[stable].t_s / 60.0)
                                               : std::string("never")) +
                    " min)");
  if (enough) {
    const MemorySample& a = r.samples[stable];
    const MemorySample& b = r.samples.back();
    // The simulated board's trigger log (SimBoard::triggers(), host_sim's HAL, not the bridge) is
    // bounded in runs; should it grow, allow that vector's growth, capacity doubling included.
    const long grown = static_cast<long>(b.board_triggers) - static_cast<long>(a.board_triggers);
    const long board_kb =
        grown > 0 ? static_cast<long>(2 * static_cast<size_t>(grown) * sizeof(TriggerPulse) / 1024)
                  : 0;
    check(b.rss_kb - a.rss_kb <= rss_slack_kb + board_kb,
          "RSS after the map stopped growing: " + std::to_string(a.rss_kb) + " -> " +
              std::to_string(b.rss_kb) + " kB (allowed: " + std::to_string(rss_slack_kb) +
              " kB + " + std::to_string(board_kb) + " kB for the simulated board's trigger log)");
    check(static_cast<long>(b.bridge_trajectory) - static_cast<long>(a.bridge_trajectory) <=
              traj_slack,
          "bridge trajectory: " + std::to_string(a.bridge_trajectory) + " -> " +
              std::to_string(b.bridge_trajectory) + " points");
  }
  std::printf("%s\n", ok ? "soak: PASS" : "soak: FAIL");
  return ok ? 0 : 1;
}
