// handymap-sim: the HandyMap firmware in a simulated world with the bridge in-process (or over a
// pseudo-terminal), writing the map, the trajectories, the raw sensor stream and a report.
// With --http PORT the live view (the bridge's map, both trajectories, frontiers, statistics) is
// served on 127.0.0.1 during the run; --realtime-factor slows the run down enough to watch it.
// Exit codes: 0 ok, 1 runtime error (bad input file, firmware watchdog, replay divergence, I/O,
// the --http port cannot be opened), 2 usage error (unknown flag, bad value, robot preset this
// firmware build cannot run, --http with --pty or --demo).
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>

#include "hm/sim/session.hpp"

namespace {
void on_signal(int) { hm::sim::request_stop(); }
}  // namespace

int main(int argc, char** argv) {
  hm::sim::SimSettings s;
  CLI::App app{"handymap-sim: the HandyMap firmware running natively in a simulated world, in lockstep "
               "with the bridge"};
  app.add_option("--world", s.world_path, "world map (ROS map_server YAML with a 'start' pose)");
  app.add_option("--robot", s.robot, "robot preset (thesis, thesis_ideal, handyboard) or a robot YAML file")->capture_default_str();
  app.add_option("--seed", s.seed, "seed of every random stream (same seed, same bytes)")->capture_default_str();
  app.add_option("--max-sim-s", s.max_sim_s, "stop after this much simulated time, s")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--explore", s.explore, "exploration strategy of the bridge")
      ->check(CLI::IsMember({"frontier", "dfs", "none"}))
      ->capture_default_str();
  app.add_option("--cell-mm", s.cell_mm, "bridge map cell size, mm (default: the firmware's cell)")
      ->check(CLI::Range(5, 500));
  app.add_option("--out", s.out_dir, "output directory (map.pgm/yaml/png, counts.pgm, trajectory.csv, "
                                     "sensors.csv, report.json, report.html)");
  auto* pty = app.add_flag("--pty", s.pty, "firmware UART on a pseudo-terminal for handymap-bridge; real time");
  app.add_option("--pty-link", s.pty_link, "make PATH a symbolic link to the pseudo-terminal")->needs(pty);
  auto* faults = app.add_option("--link-faults", s.link_fault_rate,
                                "inject UART byte faults (drop/flip/duplicate/insert) at this rate per byte, "
                                "both directions, in-process or on the pty")
                     ->check(CLI::Range(0.0, 0.1));
  auto* replay = app.add_option("--replay", s.replay_path, "re-run firmware and bridge on a recorded sensors.csv")
                     ->check(CLI::ExistingFile);
  auto* demo = app.add_option("--demo", s.demo, "square: the lab's odometry square; landmark: tape-line correction")
                   ->check(CLI::IsMember({"square", "landmark"}));
  app.add_option("--progress-s", s.progress_s, "progress line period in simulated s (0 = none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--pose-hz", s.pose_hz, "bridge PoseCorrection rate, Hz (0 = off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  auto* http = app.add_option("--http", s.http_port,
                               "serve the live view on http://127.0.0.1:PORT/ during the run (0 = any free port)")
                   ->check(CLI::Range(0, 65535));
  app.add_option("--http-linger", s.http_linger_s,
                 "keep serving the final map this many wall-clock s after the run (negative = until Ctrl-C)")
      ->needs(http)
      ->capture_default_str();
  app.add_option("--realtime-factor", s.realtime_factor,
                 "pace the run at this many simulated s per wall-clock s (0 = as fast as possible)")
      ->capture_default_str();  // range checked by run_sim_main
  bool no_imu = false;
  app.add_flag("--no-imu", no_imu, "do not feed the simulated IMU to the bridge");
  pty->excludes(replay);
  demo->excludes(replay);
  demo->excludes(pty);
  faults->excludes(replay);
  faults->excludes(demo);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return hm::sim::kExitUsage;
  }
  s.imu = !no_imu;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  return hm::sim::run_sim_main(s, stdout, stderr);
}
