// handymap-bridge: the Raspberry Pi program next to the board. Opens the serial port, runs
// BridgeCore (handshake, fusion, mapping, exploration) and exports the map on exit, on
// SIGINT/SIGTERM (then exits 130/143) and on demand (SIGUSR1); each export also writes
// report.html (the map, trajectories and report as one offline page). With --http PORT the live
// view is served on 127.0.0.1 while it runs (and --http-linger S seconds after); --http-bind ADDR
// serves it on another address (0.0.0.0: every interface, to watch from a laptop), where every
// data request needs the access token (--http-token, or one generated and printed with the URL).
//
// --check runs the board's self-test instead and prints a PASS / FAIL table (board_check_cli.cpp).
//
// Exit codes: 0 done / --max-s reached / check passed; 2 bad arguments (CLI11 parse errors use
// CLI11's codes); 3 serial port error; 4 IMU error; 5 export failure; 6 the live view cannot be
// opened (port in use, address not on this machine); 7 a check item FAILed; 8 the board ran no
// self-test;
// 130 SIGINT; 143 SIGTERM (a signal during --http-linger only ends the linger).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "board_check_cli.hpp"
#include "hm/bridge/check/board_check.hpp"
#include "hm/bridge/fusion/imu.hpp"
#include "hm/bridge/fusion/replay.hpp"
#include "hm/bridge/link/bridge_core.hpp"
#include "hm/bridge/link/transport.hpp"
#include "hm/bridge/live/bridge_hooks.hpp"
#include "hm/bridge/live/http_access.hpp"
#include "hm/bridge/live/live_session.hpp"
#include "hm/bridge/live/report_html.hpp"
#include "hm/bridge/mapping/export.hpp"
#include "replay_log_cli.hpp"

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
volatile std::sig_atomic_t g_export_request = 0;

void on_stop(int sig) {
  g_stop_signal = sig;
}
void on_export(int) {
  g_export_request = 1;
}

double monotonic_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

void log_line(const std::string& s) {
  std::fprintf(stderr, "handymap-bridge: %s\n", s.c_str());
}

/// IMU feed of the program: hardware or CSV samples moved into a queue BridgeCore reads.
struct ImuFeed {
  std::string kind = "none";
  hm::fusion::SimulatedImu queue;
  hm::fusion::Mpu9250I2c mpu;
  hm::fusion::CsvImuReplay csv;
  bool have_next = false;
  hm::fusion::ImuSample next;
  double csv_offset_s = 0.0;
  double next_read_s = 0.0;

  /// Moves the samples due at now_s into the queue.
  void service(double now_s) {
    if (kind == "i2c") {
      if (now_s < next_read_s) return;
      next_read_s = now_s + 0.005;
      hm::fusion::ImuSample s;
      if (mpu.next(s) == hm::Status::Ok) queue.push(s);
    } else if (kind == "csv") {
      for (;;) {
        if (!have_next) {
          if (csv.next(next) != hm::Status::Ok) return;
          next.time_s += csv_offset_s;
          have_next = true;
        }
        if (next.time_s > now_s) return;
        queue.push(next);
        have_next = false;
      }
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "handymap-bridge: serial link, fusion, mapping and exploration for a HandyMap board"};
  bool list_ports = false;
  std::string port;
  int baud = 115200;
  std::string explore = "frontier";
  std::string imu = "none";
  std::string out_dir = "out";
  double max_s = 0.0;
  double pose_hz = 2.0;
  bool slam = hm::slam::SlamConfig{}.enabled;
  bool rest_stops = true;
  double cell_mm = 50.0;
  double sonar_noise_frac = hm::mapping::SonarModelParams{}.range_sigma_frac;
  bool keep_running = false;
  int http_port = -1;
  std::string http_bind = hm::live::kDefaultBindAddress;
  std::string http_token;
  double http_linger_s = 0.0;
  std::string replay_log_path;
  bool check = false;
  double check_timeout_s = hm::check::CheckConfig{}.test_timeout_s;
  app.add_flag("--list-ports", list_ports, "list serial ports with descriptions and exit");
  app.add_flag("--check", check,
               "run the board's self-test (sonars, wheels and encoders, light/ground sensors) "
               "and print PASS / FAIL per item with the pin to check; needs --port");
  app.add_option("--check-timeout", check_timeout_s,
                 "give up when the self-test report has not come this many s after the board "
                 "took the command")
      ->check(CLI::Range(15.0, 600.0))
      ->capture_default_str();
  app.add_option("--port", port, "serial port, e.g. /dev/ttyACM0 (or the simulator's pty link)");
  app.add_option("--baud", baud, "baud rate (8N1)")->capture_default_str();
  app.add_option("--explore", explore, "exploration strategy")
      ->check(CLI::IsMember({"frontier", "dfs", "none"}))
      ->capture_default_str();
  app.add_option("--imu", imu, "IMU source: sim | csv:FILE | i2c:/dev/i2c-N | none")
      ->capture_default_str();
  app.add_option("--out", out_dir, "export directory")->capture_default_str();
  app.add_option("--max-s", max_s, "stop (and export) after this many seconds; 0 = no limit")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--pose-hz", pose_hz, "PoseCorrection rate, Hz (0 = off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--slam", slam, "scan matching against the map and loop closure (on/off)")
      ->capture_default_str();
  app.add_option("--rest-stops", rest_stops,
                 "stop the robot for a gyro-bias rest when the heading error built up since the "
                 "last rest passes half a map cell at the sonar's range (on/off)")
      ->capture_default_str();
  app.add_option("--cell-mm", cell_mm, "map cell size, mm (should equal the firmware's)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--sonar-noise", sonar_noise_frac,
                 "the sonars' random range error per ping, as a fraction of the range (the "
                 "thesis's HC-SR04: 0.03); the sonar model's range spread")
      ->check(CLI::Range(0.0, 0.5))
      ->capture_default_str();
  app.add_flag("--keep-running", keep_running, "keep running after exploration is done");
  auto* http =
      app.add_option(
             "--http", http_port,
             "serve the live view on http://ADDR:PORT/ while running (ADDR from --http-bind; "
             "0 = any free port)")
          ->check(CLI::Range(0, 65535));
  auto* http_bind_opt =
      app.add_option("--http-bind", http_bind,
                     "address of the live view: 127.0.0.1 serves this machine only; 0.0.0.0 "
                     "every interface (to watch from a laptop), with an access token")
          ->capture_default_str();
  auto* http_token_opt =
      app.add_option("--http-token", http_token,
                     "access token of the live view on --http-bind (16+ of A-Z a-z 0-9 - . _ ~; "
                     "default: generated and printed with the URL)");
  app.add_option("--http-linger", http_linger_s,
                 "keep serving the final map this many s after the run (negative = until Ctrl-C)")
      ->needs(http)
      ->capture_default_str();
  app.add_option("--replay-log", replay_log_path,
                 "map a recorded range log (docs/log-format.md) without a board: writes the map "
                 "and report to --out")
      ->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);

  if (check && (!replay_log_path.empty() || list_ports)) {
    log_line("--check excludes --replay-log and --list-ports");
    return 2;
  }
  if (!replay_log_path.empty()) {
    if (!port.empty()) {
      log_line("--replay-log and --port exclude each other");
      return 2;
    }
    return replay_log(replay_log_path, out_dir, cell_mm, sonar_noise_frac);
  }

  if (list_ports) {
    std::string error;
    const std::vector<hm::link::PortInfo> ports = hm::link::list_serial_ports(&error);
    if (!error.empty()) {
      log_line(error);
      return 3;
    }
    if (ports.empty()) std::printf("no serial ports found\n");
    for (const auto& p : ports)
      std::printf("%-24s %-10s %s\n", p.path.c_str(), p.transport.c_str(), p.description.c_str());
    return 0;
  }
  if (port.empty()) {
    log_line("--port is required (see --list-ports)");
    return 2;
  }
  const std::string baud_error = hm::link::check_baud(baud);
  if (!baud_error.empty()) {
    log_line(baud_error);
    return 2;
  }
  if (check) return run_board_check(port, baud, check_timeout_s);

  const hm::live::HttpOptions http_options{http_port, http_bind_opt->count() > 0, http_bind,
                                           http_token_opt->count() > 0, http_token};
  const std::string http_error = hm::live::check_http_options(http_options);
  if (!http_error.empty()) {
    log_line(http_error);
    return 2;
  }

  ImuFeed feed;
  if (imu.rfind("csv:", 0) == 0) {
    feed.kind = "csv";
    if (feed.csv.open(imu.substr(4)) != hm::Status::Ok) {
      log_line("imu: " + feed.csv.last_error());
      return 4;
    }
  } else if (imu.rfind("i2c:", 0) == 0) {
    feed.kind = "i2c";
    hm::fusion::Mpu9250Config mc;
    mc.device = imu.substr(4);
    feed.mpu.set_clock(monotonic_s);
    if (feed.mpu.open(mc) != hm::Status::Ok) {
      log_line("imu: " + feed.mpu.last_error());
      return 4;
    }
  } else if (imu == "sim") {
    feed.kind = "sim";
    log_line("imu sim: samples come from the in-process simulator only; none over a serial port");
  } else if (imu != "none") {
    log_line("bad --imu '" + imu + "' (sim, csv:FILE, i2c:/dev/i2c-N or none)");
    return 2;
  }

  // The live view before the serial port: a busy --http port fails fast, whatever the board does.
  std::unique_ptr<hm::live::LiveSession> live;
  if (http_port >= 0) {
    hm::live::LiveServerConfig lc;
    lc.host = http_bind;
    lc.port = http_port;
    lc.token = http_token;
    std::string error;
    live = hm::live::start_live_session(lc, stdout, "handymap-bridge", &error);
    if (!live) {
      log_line("--http " + std::to_string(http_port) + ": live view: " + error);
      return 6;
    }
  }

  hm::link::ReconnectingSerial serial(port, baud);
  if (serial.open() != hm::Status::Ok) {
    log_line(serial.last_error());
    return 3;
  }

  hm::link::BridgeConfig cfg;
  cfg.explore = explore;
  cfg.pose_correction_hz = pose_hz;
  cfg.slam.enabled = slam;
  if (!rest_stops) cfg.rest_heading_budget_rad = 0.0;
  cfg.map.resolution_m = cell_mm / 1000.0;
  cfg.map.sonar.range_sigma_frac = sonar_noise_frac;
  cfg.log = log_line;
  hm::link::BridgeCore core(cfg, feed.kind == "none" || feed.kind == "sim" ? nullptr : &feed.queue);

  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);
  std::signal(SIGUSR1, on_export);

  const double start_s = monotonic_s();
  if (feed.kind == "csv") {
    hm::fusion::ImuSample first;
    if (feed.csv.next(first) == hm::Status::Ok) {
      feed.csv_offset_s = start_s - first.time_s;
      feed.next = first;
      feed.next.time_s += feed.csv_offset_s;
      feed.have_next = true;
    }
  }
  log_line("port " + port + " open at " + std::to_string(baud) + " 8N1, explore " + explore +
           ", imu " + imu + ", out " + out_dir);

  auto do_export = [&](const char* why) {
    hm::link::BridgeCore& c = core;
    // The map with its walls known from the start (the live layer goes on from it after a
    // SIGUSR1 export).
    c.refine_map();
    nlohmann::ordered_json extra;
    extra["wall_time_s"] = monotonic_s() - start_s;
    hm::mapping::IoResult r = c.export_to(out_dir, {}, extra);
    if (r.ok) r = hm::live::write_report_html(out_dir);
    if (r.ok) {
      log_line(std::string("exported map to ") + out_dir + "/ (" + why + "), report " + out_dir +
               "/report.html");
    } else {
      log_line("export failed: " + r.error);
    }
    return r.ok;
  };

  std::vector<uint8_t> tx;
  std::vector<uint8_t> rx(4096);
  double next_progress_s = start_s + 5.0;
  bool was_connected = true;
  int exit_code = 0;
  for (;;) {
    const double now_s = monotonic_s();
    if (g_stop_signal != 0) {
      const int sig = g_stop_signal;
      log_line(sig == SIGINT ? "SIGINT: exporting and exiting" : "SIGTERM: exporting and exiting");
      exit_code = 128 + sig;
      break;
    }
    if (g_export_request != 0) {
      g_export_request = 0;
      do_export("SIGUSR1");
    }
    if (max_s > 0.0 && now_s - start_s >= max_s) {
      log_line("--max-s reached");
      break;
    }
    if (core.exploration_done() && !keep_running) break;

    if (serial.service(now_s)) core.on_transport_reopened(now_s);
    if (was_connected && !serial.connected())
      log_line("link lost: " + serial.last_error() + "; reopening with backoff");
    if (!was_connected && serial.connected()) log_line("link: " + port + " reopened");
    was_connected = serial.connected();

    size_t got = 0;
    serial.read(rx.data(), rx.size(), &got);
    if (got > 0) core.on_bytes(rx.data(), got, now_s);
    feed.service(now_s);
    core.poll(now_s, tx);
    if (!tx.empty()) {
      size_t sent = 0;
      serial.write(tx.data(), tx.size(), &sent);
      tx.erase(tx.begin(), tx.begin() + static_cast<std::ptrdiff_t>(sent));
      if (tx.size() > 65536 || !serial.connected()) tx.clear();  // stale commands: resent anyway
    }
    if (now_s >= next_progress_s) {
      next_progress_s = now_s + 5.0;
      const hm::mapping::Pose2 p = core.fused_pose();
      char buf[200];
      std::snprintf(buf, sizeof(buf),
                    "t=%.0f s %s, pose (%.2f, %.2f) m, %.1f m driven, %llu strips", now_s - start_s,
                    core.linked()
                        ? "linked"
                        : (core.handshake_error().empty() ? "waiting for Hello" : "refused"),
                    p.x_m, p.y_m, core.distance_m(),
                    static_cast<unsigned long long>(core.stats().strips_applied));
      log_line(buf);
    }
    if (live) hm::live::publish_bridge(*live, core);  // rate-limited; a clock read when not due
    if (got == 0) ::usleep(2000);
  }
  log_line(core.stats_line());
  if (core.exploration_done()) log_line("exploration done: " + core.exploration_reason());
  if (!do_export(exit_code == 0 ? "exit" : "signal") && exit_code == 0) exit_code = 5;
  if (live) {
    hm::live::publish_bridge(*live, core, nullptr, true);
    if (http_linger_s != 0.0 && exit_code == 0) {
      log_line("run over; the live view at " + live->server.url() + " stays up " +
               (http_linger_s > 0.0
                    ? "for " + std::to_string(static_cast<int>(http_linger_s)) + " s"
                    : "until Ctrl-C") +
               " (Ctrl-C ends it)");
      const double end_s = monotonic_s() + http_linger_s;
      while (g_stop_signal == 0 && (http_linger_s < 0.0 || monotonic_s() < end_s)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
  }
  return exit_code;
}
