// The report of a run (report.json and the summary on stdout) and its exported files, the same for
// every program and mode: the common keys, then the firmware target's own section.
#pragma once

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "hm/bridge/link/bridge_core.hpp"
#include "hm/bridge/mapping/accuracy.hpp"
#include "hm/sim/fault_peer.hpp"
#include "hm/sim/peers.hpp"
#include "hm/sim/run_loop.hpp"
#include "hm/sim/run_pipeline.hpp"

namespace hm::sim {

/// Coverage against the truth over a run, sampled every few simulated seconds (issue 15: the
/// explorers are compared on the time to 95 % coverage).
struct CoverageTimes {
  double time_to_90_s = -1.0;  ///< first sample at >= 90 % coverage, simulated s (-1: never)
  double time_to_95_s = -1.0;  ///< first sample at >= 95 % coverage, simulated s (-1: never)
  nlohmann::ordered_json curve =
      nlohmann::ordered_json::array();  ///< [[sim s, coverage], ...] every 30 s
};

/// Everything a finished run's report and outputs are made of (pointers null when absent).
struct RunOutcome {
  const RunSettings& settings;
  const RunPlan& plan;
  const FirmwareTarget& target;
  const LoopResult& loop;
  const link::BridgeCore* core = nullptr;     ///< the in-process bridge
  const PtyPeer* pty = nullptr;               ///< the pseudo-terminal
  const FaultPeer* faults = nullptr;          ///< link faults
  const mapping::TruthGrid* truth = nullptr;  ///< ground truth in the map frame
  const CoverageTimes* coverage = nullptr;    ///< coverage over time (a simulated run with a truth)
};

/// The run's own report keys: mode, world, robot, seed, explore, cell_mm, stop_reason, times and
/// speed-ups, distance, collisions; with the bridge its exploration state and the map scores
/// (coverage, accuracy, occupied_recall, ... against the truth) and, when sampled, time_to_90_s,
/// time_to_95_s and coverage_curve; with a robot the true pose,
/// estimate_error_m and odometry_error_m; then the target's section, link_faults and notes.
nlohmann::ordered_json build_report(const RunOutcome& o);

/// The figures of a run in progress that the live view shows beside the bridge's report, under the
/// same keys as build_report(): sim_time_s and, with a robot, estimate_error_m and
/// odometry_error_m; with @p score also the map scores (coverage, accuracy, occupied_recall, ...),
/// which cost a pass over the truth grid.
nlohmann::ordered_json live_figures(const RunOutcome& o, bool score);

/// Writes trajectory.csv, sensors.csv (when the target recorded inputs) and, with the bridge, its
/// map export and report.json merged with @p rep, plus report.html; without it report.json and a
/// report.html saying the map is in handymap-bridge. Returns kExitOk, or kExitRuntime after
/// printing
/// "<program>: <why>" to @p err.
int write_run_outputs(const RunOutcome& o, const nlohmann::ordered_json& rep, std::FILE* err);

/// Prints @p full (less its "link" section), the map preview with the bridge, and the speed-up
/// line (with the outputs' location) to @p out.
void print_run_summary(const RunOutcome& o, const nlohmann::ordered_json& full, std::FILE* out);

/// The progress line: "<program>: t=... s sim, ...x real time, ... m driven" plus the target's
/// note and, with the bridge, coverage and frontiers left. @p busy_wall_s: wall time in steps, s.
/// @p coverage: the map's coverage when the caller has it (a CoverageProbe's, the same figure in
/// a fraction of the time); NaN scores the map here.
std::string progress_line(const RunOutcome& o, double busy_wall_s, double coverage);

/// A speed ratio for humans: two decimals below 10, none above.
std::string speed_text(double ratio);

}  // namespace hm::sim
