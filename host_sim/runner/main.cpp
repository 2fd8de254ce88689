// handymap-sim: the HandyMap firmware in a simulated world with the bridge in-process (or over a
// pseudo-terminal), writing the map, the trajectories, the raw sensor stream and a report.
// With --http PORT the live view (the bridge's map, both trajectories, frontiers, statistics) is
// served on 127.0.0.1 during the run (--http-bind ADDR: on another address, with an access
// token); --realtime-factor slows the run down enough to watch it.
// Exit codes: 0 ok, 1 runtime error (bad input file, firmware watchdog, replay divergence, I/O,
// the live view cannot be opened), 2 usage error (unknown flag, bad value, robot preset this
// firmware build cannot run, --http with --pty or --demo, a bad --http-bind or --http-token).
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>

#include "hm/sim/run_options.hpp"
#include "hm/sim/session.hpp"

namespace {
void on_signal(int) {
  hm::sim::request_stop();
}
}  // namespace

int main(int argc, char** argv) {
  hm::sim::SimSettings s;
  CLI::App app{
      "handymap-sim: the HandyMap firmware running natively in a simulated world, in lockstep "
      "with the bridge"};
  const hm::sim::RunOptionHandles h = hm::sim::add_run_options(app, s);
  auto* replay = app.add_option("--replay", s.replay_path,
                                "re-run firmware and bridge on a recorded sensors.csv")
                     ->check(CLI::ExistingFile);
  auto* demo = app.add_option("--demo", s.demo,
                              "square: the lab's odometry square; landmark: tape-line correction")
                   ->check(CLI::IsMember({"square", "landmark"}));
  auto* http =
      app.add_option(
             "--http", s.http_port,
             "serve the live view on http://ADDR:PORT/ during the run (ADDR from --http-bind, "
             "default 127.0.0.1; 0 = any free port)")
          ->check(CLI::Range(0, 65535));
  app.add_option(
      "--http-bind", s.http_bind,
      "address of the live view: 127.0.0.1 serves this machine only; any other (0.0.0.0 = every "
      "interface) needs an access token");
  app.add_option("--http-token", s.http_token,
                 "access token of the live view on --http-bind (16+ of A-Z a-z 0-9 - . _ ~; "
                 "default: generated "
                 "and printed with the URL)");
  app.add_option("--http-linger", s.http_linger_s,
                 "keep serving the final map this many wall-clock s after the run (negative = "
                 "until Ctrl-C)")
      ->needs(http)
      ->capture_default_str();
  app.add_option("--realtime-factor", s.realtime_factor,
                 "pace the run at this many simulated s per wall-clock s (0 = as fast as possible)")
      ->capture_default_str();  // range checked by run_sim_main
  h.pty->excludes(replay);
  demo->excludes(replay);
  demo->excludes(h.pty);
  h.faults->excludes(replay);
  h.faults->excludes(demo);
  if (const int rc = hm::sim::parse_run_options(app, argc, argv); rc >= 0) return rc;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  return hm::sim::run_sim_main(s, stdout, stderr);
}
