// handymap-sim's runs, as functions the CLI and the tests share: a simulated (or replayed) run with
// the bridge in-process, or the pty mode for the real handymap-bridge, through the run pipeline
// (run_pipeline.hpp); and the square and landmark demos (demos.cpp) through its step loop.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "hm/sim/robot_config.hpp"
#include "hm/sim/run_loop.hpp"
#include "hm/sim/run_outputs.hpp"
#include "hm/sim/run_pipeline.hpp"
#include "hm/sim/runner.hpp"
#include "hm/sim/world.hpp"

namespace hm::sim {

/// Everything handymap-sim can ask for (see handymap-sim --help): the run options every program
/// shares, plus a replay or a demo.
struct SimSettings : RunSettings {
  std::string replay_path;  ///< re-run firmware and bridge on a recorded sensors.csv
  std::string demo;         ///< "", "square" or "landmark"
};

/// Runs what @p s asks for, writing outputs to s.out_dir (report.html beside report.json), the
/// report, the preview and, with s.http_port >= 0, the live view's URL to @p out, and progress and
/// errors to @p err. Returns the exit code (kExitRuntime when the live view's port cannot be
/// opened, kExitUsage for --http with --pty or --demo).
int run_sim_main(const SimSettings& s, std::FILE* out, std::FILE* err);

/// Runs the demo s.demo ("square" or "landmark") with robot s.robot and seed s.seed, printing
/// its results to @p out (errors to @p err). Returns kExitOk when every pass completed, else
/// kExitRuntime (kExitUsage for a robot this build cannot run). Throws SimError as the demos do.
int run_demo(const SimSettings& s, std::FILE* out, std::FILE* err);

/// Result of one run of the square demo.
struct SquareResult {
  std::string method;      ///< "firmware Mode Square" or "Goal-mode waypoints"
  bool completed = false;  ///< the square finished (robot stopped) before 120 s
  double sim_s = 0.0;
  double error_m = 0.0;            ///< true distance of the end point from the start
  double heading_error_deg = 0.0;  ///< true final heading minus the intended one
  double firmware_error_m = 0.0;   ///< distance of the firmware's own end pose from the start
  double odometry_error_m = 0.0;   ///< firmware belief minus truth at the end
  double distance_m = 0.0;
  uint32_t collisions = 0;
};

/// The lab's square (914 mm legs, 90 degree turns) in an open 4 x 4 m room: the firmware's Mode
/// Square when this build accepts it, else Goal-mode waypoints at the four corners. @p zero_errors:
/// the robot's slip and systematic errors set to 0. Throws SimError when the robot cannot run on
/// this firmware.
SquareResult run_square_demo(RobotConfig robot, uint64_t seed, bool zero_errors);

/// One landmark correction seen during the landmark demo.
struct LandmarkFix {
  double t_s = 0.0;
  double error_before_m = 0.0;  ///< |firmware pose - truth| just before
  double error_after_m = 0.0;   ///< just after
};

/// Result of one run of the landmark demo.
struct LandmarkResult {
  bool completed = false;
  double sim_s = 0.0;
  int landmarks = 0;   ///< tape lines given to the firmware
  uint16_t fixes = 0;  ///< accepted corrections (AppStatus::landmark_fixes)
  uint16_t rejects = 0;
  double final_error_m = 0.0;  ///< |firmware pose - truth| at the end
  double max_error_m = 0.0;    ///< largest |firmware pose - truth| on the way
  std::vector<LandmarkFix> fix_log;
};

/// Two laps of a 3 m square in a 5 x 5 m room with four tape lines crossing the path, the robot
/// fitted with a ground sensor where the firmware expects it and given a 3 % wheel-size error
/// (both wheels; base-width error 0, slip as the preset). @p use_landmarks: give the firmware
/// the tape table (else it sees the tape but cannot match it).
LandmarkResult run_landmark_demo(RobotConfig robot, uint64_t seed, bool use_landmarks);

}  // namespace hm::sim
