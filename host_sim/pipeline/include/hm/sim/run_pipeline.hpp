// The run pipeline every simulator program goes through: given a firmware target, it chooses and
// connects the peer (the bridge in-process, or a pseudo-terminal for the real handymap-bridge),
// optionally behind link faults, feeds the IMU to the bridge, runs the step loop with progress
// and stop checks, and builds the report and the exported files. A program differs only in the
// target it plugs in and what its RunPlan says.
#pragma once

#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "hm/sim/firmware_target.hpp"
#include "hm/sim/run_loop.hpp"
#include "hm/sim/world.hpp"

namespace hm::sim {

/// Exit codes: 0 ok, 1 runtime error, 2 usage error (bad argument value, incompatible robot).
constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;

/// The options every run program shares (handymap-sim and handymap-avrsim --help).
struct RunSettings {
  std::string world_path;        ///< world YAML (map_server format with a start pose)
  std::string robot = "thesis";  ///< preset name or YAML path
  uint64_t seed = 1;
  double max_sim_s = 900.0;
  std::string explore = "frontier";
  int cell_mm = 0;      ///< bridge map cell; 0 = the firmware's
  std::string out_dir;  ///< "" = write nothing
  bool pty = false;
  std::string pty_link;
  double link_fault_rate = 0.0;  ///< per-byte fault probability on the UART, both directions
                                 ///< (drop, bit flip, duplicate, insert; FaultPeer); 0 = none
  double progress_s = 10.0;      ///< progress line period (simulated s); 0 = none
  double settle_s = 1.0;         ///< simulated time after exploration is done (last map traffic)
  double pose_hz = 2.0;          ///< bridge PoseCorrection rate (as handymap-bridge --pose-hz)
  bool imu = true;               ///< feed the simulated IMU to the bridge's EKF
  bool slam = false;             ///< the bridge's scan matching and loop closure (issue 13)
  bool rest_stops = true;      ///< the bridge's rest stops (BridgeConfig::rest_heading_budget_rad)
  bool print_report = true;    ///< print the report summary and the map preview on stdout
  int http_port = -1;          ///< live view on http_bind:PORT during the run (0 = any free
                               ///< port, -1 = none); in-process bridge only
  std::string http_bind;       ///< live view address ("" = 127.0.0.1); any other needs a token
  std::string http_token;      ///< its access token ("" = generated where one is needed)
  double http_linger_s = 0.0;  ///< wall-clock s to keep serving the final map after the run
  double realtime_factor = 0.0;  ///< pace the run at this many simulated s per wall-clock s
                                 ///< (0 = as fast as possible); the pty always runs at 1
};

/// What a program tells the pipeline about its run besides the settings.
struct RunPlan {
  std::string program;           ///< message prefix, e.g. "handymap-sim"
  std::string mode;              ///< report "mode": "sim", "replay", "pty", "avrsim", ...
  std::string world_path;        ///< report "world"
  const World* world = nullptr;  ///< ground truth for the map scores (null: none)
  std::string robot_name;        ///< report "robot"
  std::string seed;              ///< report "seed"
  std::string explore;           ///< bridge explorer (replays take the recorded one)
  int cell_mm = 0;               ///< bridge map cell, mm
  /// The sonar's random range error per ping as a fraction of the range, for the bridge's sonar
  /// model (the robot's sonar.noise_frac; negative: the bridge's default).
  double sonar_noise_frac = -1.0;
  double link_fault_rate = 0.0;    ///< as RunSettings (replays take the recorded one)
  uint64_t fault_seed = 0;         ///< seeds the link faults
  bool replay = false;             ///< the target replays a log: it alone ends the run
  std::vector<std::string> notes;  ///< report "notes" (e.g. the drive adapted to the firmware)
};

/// Runs @p target as @p s and @p plan say, writing the outputs to s.out_dir, the report summary
/// (and the map preview with the in-process bridge) to @p out, progress and errors to @p err, each
/// message prefixed with plan.program. Returns the exit code: kExitUsage for a bad explorer,
/// kExitRuntime when the pty or the live view cannot be opened, the run failed (watchdog, replay
/// divergence, CPU stopped) or an output cannot be written.
int run_pipeline(const RunSettings& s, const RunPlan& plan, FirmwareTarget& target, std::FILE* out,
                 std::FILE* err);

/// Loads the world @p arg names (a path, a suite world name or shared/NAME: resolve_world_path)
/// into @p world, checking it has a start pose. Returns kExitOk, or kExitRuntime after printing
/// "<program>: <why>" to @p err (for a name that is no world, also the names that are).
int load_world_checked(const std::string& arg, const std::string& program,
                       std::optional<World>& world, std::FILE* err);

}  // namespace hm::sim
