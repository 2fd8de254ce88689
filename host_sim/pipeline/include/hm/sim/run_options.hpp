// The command-line options every run program shares (CLI11), so that handymap-sim and
// handymap-avrsim spell, check and document them the same way. Header-only: only the programs'
// main() files include it (they link CLI11).
#pragma once

#include <CLI/CLI.hpp>

#include "hm/sim/run_pipeline.hpp"

namespace hm::sim {

/// Options a program may refine after add_run_options() (required(), excludes(), ...).
struct RunOptionHandles {
  CLI::Option* world = nullptr;   ///< --world
  CLI::Option* pty = nullptr;     ///< --pty
  CLI::Option* faults = nullptr;  ///< --link-faults
};

/// Adds --world --robot --seed --max-sim-s --explore --cell-mm --out --pty --pty-link
/// --link-faults --progress-s --pose-hz --no-imu --slam to @p app, bound to @p s (which must
/// outlive it).
inline RunOptionHandles add_run_options(CLI::App& app, RunSettings& s) {
  RunOptionHandles h;
  h.world = app.add_option("--world", s.world_path,
                           "world map: a ROS map_server YAML with a 'start' pose, a world of "
                           "host_sim/worlds by name (thesis_room) or shared/NAME");
  app.add_option(
         "--robot", s.robot,
         "robot preset (thesis, thesis_ideal, handyboard, handyboard_ideal) or a robot YAML file")
      ->capture_default_str();
  app.add_option("--seed", s.seed, "seed of every random stream (same seed, same bytes)")
      ->capture_default_str();
  app.add_option("--max-sim-s", s.max_sim_s, "stop after this much simulated time, s")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--explore", s.explore, "exploration strategy of the in-process bridge")
      ->check(CLI::IsMember({"frontier", "dfs", "none"}))
      ->capture_default_str();
  app.add_option("--cell-mm", s.cell_mm, "bridge map cell size, mm (default: the firmware's cell)")
      ->check(CLI::Range(5, 500));
  app.add_option("--out", s.out_dir,
                 "output directory (map.pgm/yaml/png, counts.pgm, window.pgm/png, trajectory.csv, "
                 "sensors.csv, report.json, report.html)");
  h.pty = app.add_flag("--pty", s.pty,
                       "firmware UART on a pseudo-terminal for handymap-bridge; real time");
  app.add_option("--pty-link", s.pty_link, "make PATH a symbolic link to the pseudo-terminal")
      ->needs(h.pty);
  h.faults =
      app.add_option("--link-faults", s.link_fault_rate,
                     "inject UART byte faults (drop/flip/duplicate/insert) at this rate per byte, "
                     "both directions, in-process or on the pty")
          ->check(CLI::Range(0.0, 0.1));
  app.add_option("--progress-s", s.progress_s, "progress line period in simulated s (0 = none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--pose-hz", s.pose_hz, "bridge PoseCorrection rate, Hz (0 = off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag_callback(
      "--no-imu", [&s] { s.imu = false; }, "do not feed the simulated IMU to the bridge");
  app.add_option("--slam", s.slam, "bridge scan matching against its map and loop closure (on/off)")
      ->capture_default_str();
  app.add_option("--rest-stops", s.rest_stops,
                 "bridge stops the robot for a gyro-bias rest when the heading error it builds up "
                 "since the last rest passes half a map cell at the sonar's range (on/off)")
      ->capture_default_str();
  return h;
}

/// Parses @p argv into @p app. Returns -1 when the run should go ahead, else the exit code: 0 after
/// --help, kExitUsage after a parse error (CLI11 has printed the message).
inline int parse_run_options(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitUsage;
  }
  return -1;
}

}  // namespace hm::sim
