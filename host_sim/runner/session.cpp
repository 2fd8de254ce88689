// handymap-sim's runs (see session.hpp).
#include "hm/sim/session.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <thread>

#include "hm/app/app.hpp"
#include "hm/bridge/live/bridge_hooks.hpp"
#include "hm/bridge/live/live_session.hpp"
#include "hm/bridge/live/report_html.hpp"
#include "hm/bridge/mapping/coverage_probe.hpp"
#include "hm/bridge/mapping/export.hpp"
#include "hm/sim/fault_peer.hpp"
#include "hm/sim/peers.hpp"
#include "hm/sim/sensor_log.hpp"
#include "hm/sim/sim_error.hpp"

namespace hm::sim {
namespace {

using geo::kPi;
using geo::wrap_rad;
volatile std::sig_atomic_t g_stop = 0;

double wall_now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

Pose2 firmware_pose() {
  const app::AppStatus& st = app::app_status();
  return geo::pose_of_mm_bam(st.x_mm, st.y_mm, st.heading_bam);
}

using geo::distance_m;

/// Loads the robot; unknown preset names are usage errors, bad files runtime errors.
int load_robot_checked(const std::string& name, RobotConfig& out, std::FILE* err) {
  try {
    out = load_robot(name);
  } catch (const SimError& e) {
    std::fprintf(err, "handymap-sim: %s\n", e.what());
    return e.problem().rfind("unknown robot preset", 0) == 0 ? kExitUsage : kExitRuntime;
  }
  const std::string why = firmware_compatibility(out);
  if (!why.empty()) {
    std::fprintf(err, "handymap-sim: %s\n", why.c_str());
    return kExitUsage;
  }
  return kExitOk;
}

nlohmann::ordered_json pose_json(const Pose2& p) { return {p.x_m, p.y_m, p.theta_rad}; }

nlohmann::ordered_json firmware_json() {
  const app::AppStatus& st = app::app_status();
  return {{"rx_frames", st.rx_frames},         {"rx_rejected", st.rx_rejected},
          {"tx_frames", st.tx_frames},         {"tx_dropped", st.tx_dropped},
          {"sonar_readings", st.sonar_readings}, {"sonar_rejected", st.sonar_rejected},
          {"strips_sent", st.strips_sent},     {"strips_dropped", st.strips_dropped},
          {"scrolls_deferred", st.scrolls_deferred}, {"window_restarts", st.window_restarts},
          {"deltas_sent", st.deltas_sent},     {"landmark_fixes", st.landmark_fixes},
          {"landmark_rejects", st.landmark_rejects}, {"loop_overruns", st.loop_overruns}};
}

nlohmann::ordered_json fault_json(const FaultPeer& f, double rate) {
  auto dir = [](const FaultCounters& c) {
    return nlohmann::ordered_json{{"bytes_in", c.bytes_in},     {"dropped", c.dropped},
                                  {"flipped", c.flipped},       {"duplicated", c.duplicated},
                                  {"inserted", c.inserted},     {"faults", c.faults()}};
  };
  return {{"rate_per_byte", rate}, {"to_bridge", dir(f.up())}, {"to_firmware", dir(f.down())}};
}

size_t frontier_count(const link::BridgeCore& core) {
  const auto* fe = dynamic_cast<const mapping::FrontierExplorer*>(core.explorer());
  return fe != nullptr ? fe->frontiers().size() : 0;
}

/// A small open room (walls two cells thick) for the demos.
World open_room(double size_m, double res_m, const Pose2& start, std::vector<TapeLine> tapes) {
  const int n = static_cast<int>(std::lround(size_m / res_m));
  std::vector<int16_t> cells(static_cast<size_t>(n) * static_cast<size_t>(n), kCellFree);
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      if (x < 2 || y < 2 || x >= n - 2 || y >= n - 2) cells[static_cast<size_t>(y * n + x)] = kCellOccupied;
    }
  }
  World w(n, n, res_m, Pose2{}, std::move(cells));
  w.set_start(start);
  w.set_tapes(std::move(tapes));
  return w;
}

/// Runs the firmware against a scripted peer until every waypoint is reached and the motors have
/// been off for 0.5 s, or max_s. Calls on_step after every step.
template <typename F>
bool drive_waypoints(Runner& r, CommandPeer& peer, size_t n_points, double max_s, F on_step) {
  r.set_peer(&peer);
  double idle_since_s = -1.0;
  while (r.step()) {
    on_step();
    const app::AppStatus& st = app::app_status();
    const bool finished = st.waypoint_count == n_points && st.waypoint_index == st.waypoint_count;
    const bool still = st.motors.left_duty == 0 && st.motors.right_duty == 0;
    if (finished && still) {
      if (idle_since_s < 0.0) idle_since_s = r.now_s();
      if (r.now_s() - idle_since_s >= 0.5) return true;
    } else {
      idle_since_s = -1.0;
    }
    if (r.now_s() >= max_s) return false;
  }
  return false;
}

void zero_errors(RobotConfig& robot) {
  robot.drive.left_diameter_error = 0.0;
  robot.drive.right_diameter_error = 0.0;
  robot.drive.base_width_error = 0.0;
  robot.drive.slip_sigma_sqrt_m = 0.0;
}

int run_demo(const SimSettings& s, std::FILE* out, std::FILE* err) {
  RobotConfig robot;
  if (const int rc = load_robot_checked(s.robot, robot, err); rc != kExitOk) return rc;
  const std::string note = adapt_drive_to_firmware(robot);
  if (!note.empty()) std::fprintf(err, "handymap-sim: note: %s\n", note.c_str());
  if (s.demo == "square") {
    std::fprintf(out, "square demo: robot '%s', 4 x (914 mm forward, 90 deg turn), seed %llu\n", robot.name.c_str(),
                 static_cast<unsigned long long>(s.seed));
    bool ok = true;
    for (int pass = 0; pass < 2; ++pass) {
      const SquareResult r = run_square_demo(robot, s.seed, pass == 0);
      ok = ok && r.completed;
      std::fprintf(out,
                   "  %-34s return-to-start error %5.1f mm, heading error %+5.1f deg, firmware believes "
                   "%5.1f mm (odometry error %5.1f mm), %.1f s, %u collisions, via %s%s\n",
                   pass == 0 ? "no slip, no systematic error:" : "preset slip and wheel errors:",
                   r.error_m * 1e3, r.heading_error_deg, r.firmware_error_m * 1e3, r.odometry_error_m * 1e3,
                   r.sim_s, r.collisions, r.method.c_str(), r.completed ? "" : " (NOT COMPLETED)");
    }
    return ok ? kExitOk : kExitRuntime;
  }
  std::fprintf(out, "landmark demo: robot '%s' + ground sensor, 2 laps of a 3 m square crossing 4 tape lines,\n  both wheels 3 %% larger than the firmware believes (a distance error the tape lines can fix), seed %llu\n",
               robot.name.c_str(), static_cast<unsigned long long>(s.seed));
  bool ok = true;
  for (int pass = 0; pass < 2; ++pass) {
    const LandmarkResult r = run_landmark_demo(robot, s.seed, pass == 1);
    ok = ok && r.completed;
    std::fprintf(out, "  %-22s %u corrections (%u rejected), pose error max %5.1f mm, final %5.1f mm, %.1f s%s\n",
                 pass == 0 ? "without landmarks:" : "with landmarks:", r.fixes, r.rejects, r.max_error_m * 1e3,
                 r.final_error_m * 1e3, r.sim_s, r.completed ? "" : " (NOT COMPLETED)");
    for (const LandmarkFix& f : r.fix_log) {
      std::fprintf(out, "    t=%6.2f s crossing: pose error %5.1f mm -> %5.1f mm\n", f.t_s, f.error_before_m * 1e3,
                   f.error_after_m * 1e3);
    }
  }
  return ok ? kExitOk : kExitRuntime;
}

std::string progress_line(const Runner& r, const link::BridgeCore* core, const mapping::TruthGrid* truth) {
  char buf[300];
  const double wall = r.wall_s();
  const double speed = wall > 0.0 ? r.now_s() / wall : 0.0;
  const double d = r.robot() != nullptr ? r.robot()->body.distance_m() : (core ? core->distance_m() : 0.0);
  int n = std::snprintf(buf, sizeof(buf), "handymap-sim: t=%6.1f s sim, %5.0fx real time, %6.1f m driven", r.now_s(),
                        speed, d);
  if (core != nullptr && truth != nullptr) {
    const mapping::AccuracyResult a = mapping::score_map(core->map(), *truth, mapping::Point2{0.0, 0.0});
    n += std::snprintf(buf + n, sizeof(buf) - static_cast<size_t>(n), ", coverage %5.1f %%", a.coverage * 100.0);
  }
  if (core != nullptr && core->explorer() != nullptr) {
    std::snprintf(buf + n, sizeof(buf) - static_cast<size_t>(n), ", %zu frontiers left", frontier_count(*core));
  }
  return buf;
}

/// Starts the live view on 127.0.0.1:port (0 = any free port) and prints
/// "handymap-sim: live view at URL" to out. Returns null after printing why to err when the port
/// cannot be opened.
std::unique_ptr<live::LiveSession> open_live_view(int port, std::FILE* out, std::FILE* err) {
  live::LiveServerConfig cfg;
  cfg.host = "127.0.0.1";
  cfg.port = port;
  auto session = std::make_unique<live::LiveSession>(cfg);
  std::string error;
  if (!session->server.start(&error)) {
    std::fprintf(err, "handymap-sim: --http %d: live view: %s (port in use? --http 0 picks a free port)\n", port,
                 error.c_str());
    return nullptr;
  }
  std::fprintf(out, "handymap-sim: live view at %s\n", session->server.url().c_str());
  std::fflush(out);
  return session;
}

/// Keeps the live view serving for linger_s wall-clock seconds (negative: until SIGINT/SIGTERM).
void linger_live_view(const live::LiveSession* live, double linger_s, std::FILE* err) {
  if (live == nullptr || linger_s == 0.0 || g_stop != 0) return;
  if (linger_s > 0.0) {
    std::fprintf(err, "handymap-sim: run over; the live view at %s stays up for %.0f s (Ctrl-C ends it)\n",
                 live->server.url().c_str(), linger_s);
  } else {
    std::fprintf(err, "handymap-sim: run over; the live view at %s stays up until Ctrl-C\n",
                 live->server.url().c_str());
  }
  std::fflush(err);
  const double end_s = wall_now_s() + linger_s;
  while (g_stop == 0 && (linger_s < 0.0 || wall_now_s() < end_s)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

/// "file:///absolute/dir/report.html" for the summary line.
std::string report_url(const std::string& dir) {
  std::error_code ec;
  std::filesystem::path p = std::filesystem::absolute(std::filesystem::path(dir) / "report.html", ec);
  if (ec) p = std::filesystem::path(dir) / "report.html";
  return "file://" + p.lexically_normal().string();
}

void print_summary(const nlohmann::ordered_json& report, std::FILE* out) {
  nlohmann::ordered_json brief = report;
  brief.erase("link");
  std::fprintf(out, "%s\n", brief.dump(2).c_str());
}

int write_common_outputs(const std::string& dir, const Runner& r, bool write_sensors, std::FILE* err) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    std::fprintf(err, "handymap-sim: %s: cannot create directory: %s\n", dir.c_str(), ec.message().c_str());
    return kExitRuntime;
  }
  std::string e = write_trajectory_csv(r.trajectory(), dir + "/trajectory.csv");
  if (e.empty() && write_sensors) e = write_sensor_log(r.log(), dir + "/sensors.csv");
  if (!e.empty()) {
    std::fprintf(err, "handymap-sim: %s\n", e.c_str());
    return kExitRuntime;
  }
  return kExitOk;
}

int run_pty(const SimSettings& s, const World& world, const RobotConfig& robot, const std::string& note,
            std::FILE* out, std::FILE* err) {
  std::unique_ptr<PtyPeer> pty;
  try {
    pty = std::make_unique<PtyPeer>(s.pty_link);
  } catch (const std::exception& e) {
    std::fprintf(err, "handymap-sim: pty: %s\n", e.what());
    return kExitRuntime;
  }
  std::fprintf(err, "handymap-sim: firmware UART on %s%s%s (115200 8N1); running in real time\n",
               pty->slave_path().c_str(), s.pty_link.empty() ? "" : ", link ", s.pty_link.c_str());
  RunnerOptions ro;
  ro.seed = s.seed;
  ro.max_sim_s = s.max_sim_s;
  ro.record = !s.out_dir.empty();
  ro.progress_period_s = s.progress_s;
  ro.realtime = true;
  Runner runner(world, robot, ro);
  if (!robot.ground_sensors.empty()) runner.set_landmarks_from_world();
  std::optional<FaultPeer> faults;
  if (s.link_fault_rate > 0.0) {
    faults.emplace(pty.get(), FaultConfig::uniform(s.link_fault_rate), FaultConfig::uniform(s.link_fault_rate),
                   s.seed ^ 0x5EEDFA17u);
    runner.set_peer(&*faults);
  } else {
    runner.set_peer(pty.get());
  }
  runner.set_progress([&](double) { std::fprintf(err, "%s\n", progress_line(runner, nullptr, nullptr).c_str()); });
  runner.set_stop_check([](double) { return g_stop != 0; });
  const StopReason why = runner.run();
  if (why == StopReason::Watchdog) {
    std::fprintf(err, "handymap-sim: the firmware's watchdog expired at t=%.3f s\n", runner.now_s());
    return kExitRuntime;
  }
  nlohmann::ordered_json rep;
  rep["mode"] = "pty";
  rep["sim_time_s"] = runner.now_s();
  rep["wall_time_s"] = runner.wall_s();
  rep["distance_m"] = runner.robot()->body.distance_m();
  rep["collisions"] = runner.robot()->body.collisions();
  rep["stop_reason"] = stop_reason_name(why);
  rep["bytes_to_bridge"] = runner.bytes_to_peer();
  rep["bytes_to_firmware"] = runner.bytes_to_firmware();
  rep["bytes_dropped_unread"] = pty->bytes_dropped();
  rep["firmware_counters"] = firmware_json();
  if (faults) rep["link_faults"] = fault_json(*faults, s.link_fault_rate);
  if (!note.empty()) rep["notes"] = {note};
  if (!s.out_dir.empty()) {
    if (const int rc = write_common_outputs(s.out_dir, runner, true, err); rc != kExitOk) return rc;
    mapping::JsonReport jr;
    for (auto it = rep.begin(); it != rep.end(); ++it) jr.set(it.key(), it.value());
    mapping::IoResult w = jr.write(s.out_dir + "/report.json");
    if (w.ok) {
      // The map lives in handymap-bridge (its export has its own report.html): no image here, and
      // never a stale map.png left in the folder by an earlier run.
      const std::string path = s.out_dir + "/report.html";
      std::ofstream html(path, std::ios::binary | std::ios::trunc);
      html << live::report_html(rep, "", "HandyMap pty run report (the map is in handymap-bridge's export)");
      html.close();
      if (!html) w = mapping::IoResult{false, "cannot write " + path};
    }
    if (!w.ok) {
      std::fprintf(err, "handymap-sim: %s\n", w.error.c_str());
      return kExitRuntime;
    }
  }
  if (s.print_report) {
    print_summary(rep, out);
    if (!s.out_dir.empty()) {
      std::fprintf(out, "outputs in %s/; report %s\n", s.out_dir.c_str(), report_url(s.out_dir).c_str());
    }
  }
  return kExitOk;
}

}  // namespace

void request_stop() { g_stop = 1; }

mapping::TruthGrid truth_in_map_frame(const World& world, const Pose2& start) {
  const double res = world.resolution_m();
  const double c = std::cos(start.theta_rad), sn = std::sin(start.theta_rad);
  // The world's corners in the map frame give the grid's extent.
  double lo_x = 1e300, lo_y = 1e300, hi_x = -1e300, hi_y = -1e300;
  for (int k = 0; k < 4; ++k) {
    double wx = 0.0, wy = 0.0;
    world.map_to_world((k & 1) ? world.width_cells() * res : 0.0, (k & 2) ? world.height_cells() * res : 0.0, wx, wy);
    const double dx = wx - start.x_m, dy = wy - start.y_m;
    const double mx = c * dx + sn * dy, my = -sn * dx + c * dy;
    lo_x = std::min(lo_x, mx);
    lo_y = std::min(lo_y, my);
    hi_x = std::max(hi_x, mx);
    hi_y = std::max(hi_y, my);
  }
  mapping::TruthGrid t;
  t.resolution_m = res;
  // The grid starts at the world's own corner so that, for start headings that are multiples of
  // 90 degrees, every truth cell is exactly one world cell (no resampling blur).
  t.origin_x_m = lo_x;
  t.origin_y_m = lo_y;
  t.width = std::max<int32_t>(1, static_cast<int32_t>(std::lround((hi_x - lo_x) / res)));
  t.height = std::max<int32_t>(1, static_cast<int32_t>(std::lround((hi_y - lo_y) / res)));
  t.cells.assign(static_cast<size_t>(t.width) * static_cast<size_t>(t.height),
                 static_cast<uint8_t>(mapping::CellClass::Unknown));
  const int16_t free_max = static_cast<int16_t>(std::floor(100.0 * world.free_thresh()));
  for (int32_t j = 0; j < t.height; ++j) {
    for (int32_t i = 0; i < t.width; ++i) {
      const double mx = t.origin_x_m + (i + 0.5) * res, my = t.origin_y_m + (j + 0.5) * res;
      const double wx = start.x_m + c * mx - sn * my, wy = start.y_m + sn * mx + c * my;
      int ix = 0, iy = 0;
      if (!world.cell_of(wx, wy, ix, iy)) continue;
      mapping::CellClass k = mapping::CellClass::Unknown;
      const int16_t v = world.cell(ix, iy);
      if (world.is_solid(ix, iy)) {
        k = mapping::CellClass::Occupied;
      } else if (v >= 0 && v <= free_max) {
        k = mapping::CellClass::Free;
      }
      t.cells[static_cast<size_t>(j) * static_cast<size_t>(t.width) + static_cast<size_t>(i)] = static_cast<uint8_t>(k);
    }
  }
  return t;
}

std::string ascii_preview(const mapping::GlobalMap& map, mapping::Point2 robot, int max_cols) {
  mapping::Cell lo, hi;
  const mapping::Cell rc = map.cell_of(robot.x_m, robot.y_m);
  if (!map.observed_bounds(lo, hi)) lo = hi = rc;
  lo.x = std::min(lo.x, rc.x);
  lo.y = std::min(lo.y, rc.y);
  hi.x = std::max(hi.x, rc.x);
  hi.y = std::max(hi.y, rc.y);
  const int32_t w = hi.x - lo.x + 1;
  const int32_t k = std::max<int32_t>(1, (w + max_cols - 1) / std::max(1, max_cols));
  const int32_t ky = 2 * k;  // terminal characters are about twice as tall as wide
  std::string s;
  for (int32_t top = hi.y; top >= lo.y; top -= ky) {
    for (int32_t left = lo.x; left <= hi.x; left += k) {
      bool occ = false, fr = false, rob = false;
      for (int32_t y = top; y > top - ky && y >= lo.y; --y) {
        for (int32_t x = left; x < left + k && x <= hi.x; ++x) {
          const mapping::CellClass c = map.cell_class(mapping::Cell{x, y});
          occ = occ || c == mapping::CellClass::Occupied;
          fr = fr || c == mapping::CellClass::Free;
          rob = rob || (x == rc.x && y == rc.y);
        }
      }
      s += rob ? 'R' : occ ? '#' : fr ? '.' : ' ';
    }
    s += '\n';
  }
  return s;
}

std::string write_trajectory_csv(const std::vector<TrajectorySample>& samples, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return path + ": cannot open for writing";
  std::fputs("# true_* = ground truth in the map frame (the firmware's start frame), est_* = the bridge's "
             "fused estimate, fw_* = the firmware's odometry, world_* = ground truth in the world frame\n",
             f);
  std::fputs("t_s,true_x_m,true_y_m,true_theta_rad,est_x_m,est_y_m,est_theta_rad,fw_x_m,fw_y_m,fw_theta_rad,"
             "world_x_m,world_y_m,world_theta_rad\n",
             f);
  for (const TrajectorySample& t : samples) {
    std::fprintf(f, "%.3f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n", t.t_s, t.true_map.x_m,
                 t.true_map.y_m, t.true_map.theta_rad, t.estimate.x_m, t.estimate.y_m, t.estimate.theta_rad,
                 t.firmware.x_m, t.firmware.y_m, t.firmware.theta_rad, t.true_world.x_m, t.true_world.y_m,
                 t.true_world.theta_rad);
  }
  const bool ok = std::fflush(f) == 0 && std::ferror(f) == 0;
  std::fclose(f);
  return ok ? "" : path + ": write failed";
}

SquareResult run_square_demo(RobotConfig robot, uint64_t seed, bool zero_errs) {
  if (zero_errs) zero_errors(robot);
  adapt_drive_to_firmware(robot);
  const World world = open_room(4.0, 0.02, Pose2{2.0, 2.0, 0.0}, {});
  RunnerOptions ro;
  ro.seed = seed;
  ro.record = false;
  ro.progress_period_s = 0.0;
  ro.max_sim_s = 1e9;
  SquareResult res;
  auto finish = [&](Runner& r, double final_heading_rad) {
    res.sim_s = r.now_s();
    const Pose2 truth = r.true_pose_map();
    const Pose2 fw = firmware_pose();
    res.error_m = std::hypot(truth.x_m, truth.y_m);
    res.heading_error_deg = wrap_rad(truth.theta_rad - final_heading_rad) * 180.0 / kPi;
    res.firmware_error_m = std::hypot(fw.x_m, fw.y_m);
    res.odometry_error_m = distance_m(fw, truth);
    res.distance_m = r.robot()->body.distance_m();
    res.collisions = r.robot()->body.collisions();
  };
  {
    // The firmware's own Mode Square (straight 914 mm / turn 90 deg segments, ends facing the start
    // heading), when this firmware build accepts it.
    Runner r(world, robot, ro);
    CommandPeer peer(proto::RobotMode::Square, {});
    r.set_peer(&peer);
    bool started = false;
    double idle_since_s = -1.0;
    while (r.step()) {
      const app::AppStatus& st = app::app_status();
      const bool square = st.robot_mode == static_cast<uint8_t>(proto::RobotMode::Square);
      started = started || square;
      if (!started && r.now_s() > 1.0) break;  // Mode Square refused: fall back to waypoints
      const bool still = st.motors.left_duty == 0 && st.motors.right_duty == 0;
      if (started && !square && still) {
        if (idle_since_s < 0.0) idle_since_s = r.now_s();
        if (r.now_s() - idle_since_s >= 0.5) break;
      } else {
        idle_since_s = -1.0;
      }
      if (r.now_s() >= 120.0) break;
    }
    if (started) {
      res.method = "firmware Mode Square";
      res.completed = idle_since_s >= 0.0;
      finish(r, 0.0);
      return res;
    }
  }
  Runner r(world, robot, ro);
  constexpr int32_t kLegMm = 914;  // 36 inches
  std::vector<proto::Waypoint> pts = {{kLegMm, 0}, {kLegMm, kLegMm}, {0, kLegMm}, {0, 0}};
  CommandPeer peer(proto::RobotMode::Goal, pts);
  res.method = "Goal-mode waypoints";
  res.completed = drive_waypoints(r, peer, pts.size(), 120.0, [] {});
  finish(r, -kPi / 2.0);  // the last leg runs from (0, 914) to the start: heading -90 deg
  return res;
}

LandmarkResult run_landmark_demo(RobotConfig robot, uint64_t seed, bool use_landmarks) {
  adapt_drive_to_firmware(robot);
  // A wheel-size error (both wheels 3 % larger than configured): odometry distances come out short,
  // the error the lab's tape lines are for. No heading error, which a coordinate fix cannot undo.
  robot.drive.left_diameter_error = 0.03;
  robot.drive.right_diameter_error = 0.03;
  robot.drive.base_width_error = 0.0;
  const FirmwareGeometry g = firmware_geometry();
  robot.ground_sensors = {SensorMount{g.ground_sensor_fwd_m, 0.0, 0.0}};
  constexpr double kTape = 0.019;  // 3/4 inch electrical tape
  std::vector<TapeLine> tapes = {{1.5, 0.6, 1.5, 4.4, kTape}, {3.5, 0.6, 3.5, 4.4, kTape},
                                 {0.6, 1.5, 4.4, 1.5, kTape}, {0.6, 3.5, 4.4, 3.5, kTape}};
  const World world = open_room(5.0, 0.02, Pose2{1.0, 1.0, 0.0}, tapes);
  RunnerOptions ro;
  ro.seed = seed;
  ro.record = false;
  ro.progress_period_s = 0.0;
  ro.max_sim_s = 1e9;
  Runner r(world, robot, ro);
  LandmarkResult res;
  if (use_landmarks) res.landmarks = r.set_landmarks_from_world();
  std::vector<proto::Waypoint> pts;
  for (int lap = 0; lap < 2; ++lap) {
    for (const proto::Waypoint& p : {proto::Waypoint{3000, 0}, proto::Waypoint{3000, 3000},
                                     proto::Waypoint{0, 3000}, proto::Waypoint{0, 0}}) {
      pts.push_back(p);
    }
  }
  CommandPeer peer(proto::RobotMode::Goal, pts);
  uint16_t fixes = 0;
  double last_err = 0.0;
  res.completed = drive_waypoints(r, peer, pts.size(), 200.0, [&] {
    const double e = distance_m(firmware_pose(), r.true_pose_map());
    res.max_error_m = std::max(res.max_error_m, e);
    const uint16_t f = app::app_status().landmark_fixes;
    if (f != fixes) {
      fixes = f;
      res.fix_log.push_back(LandmarkFix{r.now_s(), last_err, e});
    }
    last_err = e;
  });
  res.sim_s = r.now_s();
  res.fixes = app::app_status().landmark_fixes;
  res.rejects = app::app_status().landmark_rejects;
  res.final_error_m = distance_m(firmware_pose(), r.true_pose_map());
  return res;
}

int run_sim_main(const SimSettings& s, std::FILE* out, std::FILE* err) {
  g_stop = 0;
  if (s.http_port >= 0 && (s.pty || !s.demo.empty())) {
    std::fprintf(err, "handymap-sim: --http shows the in-process bridge's map (sim and replay modes); %s\n",
                 s.pty ? "with --pty give handymap-bridge --http instead" : "the demos have no map to show");
    return kExitUsage;
  }
  if (s.http_port < -1 || s.http_port > 65535) {
    std::fprintf(err, "handymap-sim: --http %d: the port must be 0..65535 (0 = any free port)\n", s.http_port);
    return kExitUsage;
  }
  if (s.realtime_factor < 0.0 || !std::isfinite(s.realtime_factor)) {
    std::fprintf(err, "handymap-sim: --realtime-factor %g: must be a number >= 0 (0 = as fast as possible)\n", s.realtime_factor);
    return kExitUsage;
  }
  if (s.realtime_factor > 0.0 && (s.pty || !s.demo.empty())) {
    std::fprintf(err, "handymap-sim: --realtime-factor applies to sim and replay runs (%s)\n",
                 s.pty ? "--pty always runs in real time" : "the demos run unpaced");
    return kExitUsage;
  }
  if (!s.demo.empty()) {
    try {
      return run_demo(s, out, err);
    } catch (const std::exception& e) {
      std::fprintf(err, "handymap-sim: %s\n", e.what());
      return kExitRuntime;
    }
  }
  const bool replay = !s.replay_path.empty();
  if (!replay && s.world_path.empty()) {
    std::fprintf(err, "handymap-sim: --world is required (except with --replay or --demo)\n");
    return kExitUsage;
  }

  // ---- inputs
  std::optional<SensorLog> log;
  std::string world_path = s.world_path;
  std::string explore = s.explore;
  int cell_mm = s.cell_mm > 0 ? s.cell_mm : firmware_geometry().cell_mm;
  if (replay) {
    try {
      log = read_sensor_log(s.replay_path);
    } catch (const SimError& e) {
      std::fprintf(err, "handymap-sim: %s\n", e.what());
      return kExitRuntime;
    }
    auto meta = [&](const char* k) { auto it = log->meta.find(k); return it == log->meta.end() ? std::string() : it->second; };
    if (!meta("explore").empty()) explore = meta("explore");
    if (!meta("cell_mm").empty()) cell_mm = std::stoi(meta("cell_mm"));
    if (world_path.empty() && !meta("world").empty() && std::filesystem::exists(meta("world"))) world_path = meta("world");
  }
  std::optional<World> world;
  if (!world_path.empty()) {
    try {
      world = load_world(world_path);
    } catch (const SimError& e) {
      std::fprintf(err, "handymap-sim: %s\n", e.what());
      return kExitRuntime;
    }
    if (!world->start()) {
      std::fprintf(err, "handymap-sim: %s: the world has no start pose (key 'start: [x, y, theta]')\n", world_path.c_str());
      return kExitRuntime;
    }
  }
  RobotConfig robot;
  std::string note;
  if (!replay) {
    if (const int rc = load_robot_checked(s.robot, robot, err); rc != kExitOk) return rc;
    note = adapt_drive_to_firmware(robot);
    if (!note.empty()) std::fprintf(err, "handymap-sim: note: %s\n", note.c_str());
    if (s.pty) {
      try {
        return run_pty(s, *world, robot, note, out, err);
      } catch (const SimError& e) {
        std::fprintf(err, "handymap-sim: %s\n", e.what());
        return kExitRuntime;
      }
    }
  }

  // ---- the run: firmware + world (or log) + bridge
  link::BridgeConfig bc;
  bc.explore = explore;
  bc.map.resolution_m = cell_mm / 1000.0;
  bc.stats_log_period_s = 0.0;
  bc.pose_correction_hz = s.pose_hz;
  bc.log = [err](const std::string& line) { std::fprintf(err, "handymap-sim: bridge: %s\n", line.c_str()); };
  std::unique_ptr<BridgePeer> bridge;
  try {
    bridge = std::make_unique<BridgePeer>(bc);
  } catch (const std::invalid_argument& e) {
    std::fprintf(err, "handymap-sim: %s\n", e.what());
    return kExitUsage;
  }
  RunnerOptions ro;
  ro.seed = s.seed;
  ro.max_sim_s = s.max_sim_s;
  ro.record = !s.out_dir.empty() && !replay;
  ro.progress_period_s = s.progress_s;
  ro.realtime = s.realtime_factor > 0.0;
  ro.realtime_factor = s.realtime_factor > 0.0 ? s.realtime_factor : 1.0;
  std::unique_ptr<Runner> runner;
  try {
    runner = replay ? std::make_unique<Runner>(*log, world ? &*world : nullptr, ro)
                    : std::make_unique<Runner>(*world, robot, ro);
  } catch (const SimError& e) {
    std::fprintf(err, "handymap-sim: %s\n", e.what());
    return kExitRuntime;
  }
  Runner& r = *runner;
  // A fault run records its fault rate and seed, so that a replay injects the same faults.
  double fault_rate = s.link_fault_rate;
  uint64_t fault_seed = s.seed;
  if (!replay) {
    if (!robot.ground_sensors.empty()) r.set_landmarks_from_world();
    r.log().meta["explore"] = explore;
    r.log().meta["cell_mm"] = std::to_string(cell_mm);
    if (fault_rate > 0.0) {
      char rate[32];
      std::snprintf(rate, sizeof(rate), "%.17g", fault_rate);
      r.log().meta["link_faults"] = rate;
    }
  } else if (log->meta.count("link_faults") != 0) {
    fault_rate = std::stod(log->meta.at("link_faults"));
    fault_seed = log->meta.count("seed") != 0 ? std::stoull(log->meta.at("seed")) : 0;
  }
  std::optional<mapping::TruthGrid> truth;
  if (world) truth = truth_in_map_frame(*world, replay ? r.start_world() : *world->start());
  link::BridgeCore& core = bridge->core();
  std::optional<FaultPeer> faults;
  if (fault_rate > 0.0) {
    faults.emplace(bridge.get(), FaultConfig::uniform(fault_rate), FaultConfig::uniform(fault_rate),
                   fault_seed ^ 0x5EEDFA17u);
    r.set_peer(&*faults);
  } else {
    r.set_peer(bridge.get());
  }
  if (s.imu) r.set_imu_sink([&](const ImuRecord& rec) { bridge->push_imu(rec); });
  r.set_estimate_source([&](Pose2& p) {
    if (core.trajectory().empty()) return false;
    const mapping::Pose2 f = core.fused_pose();
    p = Pose2{f.x_m, f.y_m, f.theta_rad};
    return true;
  });
  double done_at_s = -1.0;
  // [explore] coverage over time against the truth, every kCoverageEveryS simulated seconds: the
  // first times it reaches 90 % and 95 % (the explorers' comparison, issue 15), and a coarse curve.
  constexpr double kCoverageEveryS = 5.0;
  double next_coverage_s = kCoverageEveryS;
  double t90_s = -1.0;
  double t95_s = -1.0;
  std::optional<mapping::CoverageProbe> probe;
  if (truth) probe.emplace(*truth, core.map().resolution_m(), mapping::Point2{0.0, 0.0});
  nlohmann::ordered_json coverage_curve = nlohmann::ordered_json::array();
  r.set_stop_check([&](double now_s) {
    if (g_stop != 0) r.interrupt();
    if (core.exploration_done() && done_at_s < 0.0) done_at_s = now_s;
    if (truth && now_s >= next_coverage_s) {
      next_coverage_s += kCoverageEveryS;
      const double c = probe->coverage(core.map());
      if (c >= 0.90 && t90_s < 0.0) t90_s = now_s;
      if (c >= 0.95 && t95_s < 0.0) t95_s = now_s;
      if (coverage_curve.size() < 1000 && std::fmod(now_s + 1e-6, 30.0) < kCoverageEveryS) {
        coverage_curve.push_back({std::round(now_s), std::round(c * 1000.0) / 1000.0});
      }
    }
    return done_at_s >= 0.0 && now_s >= done_at_s + s.settle_s;
  });
  r.set_progress([&](double) {
    std::fprintf(err, "%s\n", progress_line(r, &core, truth ? &*truth : nullptr).c_str());
  });
  // The live view: published from this loop, which owns the BridgeCore (publish_due() limits it
  // to a few copies per wall-clock second; the server threads never touch core).
  std::unique_ptr<live::LiveSession> live;
  if (s.http_port >= 0) {
    live = open_live_view(s.http_port, out, err);
    if (!live) return kExitRuntime;
  }
  auto publish_live = [&](bool force) {
    if (!live || (!force && !live->view.publish_due())) return;
    if (r.simulated()) {
      const Pose2 t = r.true_pose_map();
      const mapping::Pose2 truth_pose{t.x_m, t.y_m, t.theta_rad};
      live::publish_bridge(*live, core, &truth_pose, true);
    } else {
      live::publish_bridge(*live, core, nullptr, true);
    }
  };
  const double wall0 = wall_now_s();
  const std::clock_t cpu0 = std::clock();
  while (r.step()) {
    if (g_stop != 0) r.interrupt();  // replay runs have no stop check
    publish_live(false);
  }
  const StopReason why = r.stop_reason();
  const double wall_s = wall_now_s() - wall0;
  const double cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  if (why == StopReason::Watchdog) {
    std::fprintf(err, "handymap-sim: the firmware's watchdog expired at t=%.3f s (a firmware tick stalled)\n", r.now_s());
    return kExitRuntime;
  }
  if (why == StopReason::ReplayDiverged) {
    std::fprintf(err, "handymap-sim: replay diverged: %s\n", r.replay_error().c_str());
    return kExitRuntime;
  }

  // ---- report
  nlohmann::ordered_json rep;
  rep["mode"] = replay ? "replay" : "sim";
  rep["world"] = world_path;
  rep["robot"] = replay ? (log->meta.count("robot") ? log->meta.at("robot") : "") : robot.name;
  rep["seed"] = replay ? (log->meta.count("seed") ? log->meta.at("seed") : "") : std::to_string(s.seed);
  rep["explore"] = explore;
  rep["cell_mm"] = cell_mm;
  rep["stop_reason"] = stop_reason_name(why);
  rep["sim_time_s"] = r.now_s();
  rep["wall_time_s"] = wall_s;
  rep["speedup"] = wall_s > 0.0 ? r.now_s() / wall_s : 0.0;
  rep["cpu_time_s"] = cpu_s;
  rep["speedup_cpu"] = cpu_s > 0.0 ? r.now_s() / cpu_s : 0.0;  // per second of this process's CPU time
  rep["distance_m"] = r.robot() ? r.robot()->body.distance_m() : core.distance_m();
  rep["collisions"] = r.robot() ? r.robot()->body.collisions() : 0u;
  rep["exploration_done"] = core.exploration_done();
  rep["exploration_reason"] = core.exploration_reason();
  if (truth) {
    const mapping::AccuracyResult a = mapping::score_map(core.map(), *truth, mapping::Point2{0.0, 0.0});
    rep["coverage"] = a.coverage;
    rep["accuracy"] = a.accuracy;
    rep["occupied_recall"] = a.occupied_recall;
    rep["occupied_precision"] = a.occupied_precision;
    rep["walls_as_free"] = a.walls_as_free;
    rep["observable_free_cells"] = a.observable_free;
    rep["observable_occupied_cells"] = a.observable_occupied;
    rep["estimated_occupied_cells"] = a.estimated_occupied;
    rep["time_to_90_s"] = t90_s;  // [explore] -1: never reached
    rep["time_to_95_s"] = t95_s;
    rep["coverage_curve"] = coverage_curve;  // [[sim s, coverage], ...] every 30 s
  }
  if (r.robot()) {
    const Pose2 t = r.true_pose_map();
    const mapping::Pose2 f = core.fused_pose();
    rep["true_pose"] = pose_json(t);
    rep["estimate_error_m"] = std::hypot(f.x_m - t.x_m, f.y_m - t.y_m);
    rep["odometry_error_m"] = distance_m(firmware_pose(), t);
  }
  rep["runner"] = {{"step_us", r.trajectory().empty() ? 0 : static_cast<int>(ro.step_us)},
                   {"echoes", r.echoes()},
                   {"timeouts", r.timeouts()},
                   {"bytes_to_bridge", r.bytes_to_peer()},
                   {"bytes_to_firmware", r.bytes_to_firmware()}};
  rep["firmware_counters"] = firmware_json();
  if (faults) rep["link_faults"] = fault_json(*faults, fault_rate);
  if (!note.empty()) rep["notes"] = {note};

  nlohmann::ordered_json full = core.report_json();
  for (auto it = rep.begin(); it != rep.end(); ++it) full[it.key()] = it.value();
  if (live) {
    publish_live(true);
    live->view.publish_stats(full);  // the final table carries the accuracy figures
  }

  int rc = kExitOk;
  if (!s.out_dir.empty()) {
    std::vector<mapping::Trajectory> extra;
    if (r.robot()) {
      std::vector<mapping::Point2> pts;
      for (const TrajectorySample& t : r.trajectory()) pts.push_back(mapping::Point2{t.true_map.x_m, t.true_map.y_m});
      extra.push_back(mapping::true_trajectory(std::move(pts)));
    }
    if ((rc = write_common_outputs(s.out_dir, r, !replay, err)) != kExitOk) return rc;
    mapping::IoResult w = core.export_to(s.out_dir, extra, rep);
    if (w.ok) w = live::write_report_html(s.out_dir);
    if (!w.ok) {
      std::fprintf(err, "handymap-sim: %s\n", w.error.c_str());
      return kExitRuntime;
    }
  }
  if (s.print_report) {
    print_summary(full, out);
    const mapping::Pose2 f = core.fused_pose();
    std::fprintf(out, "\nmap (%d mm cells; '#' occupied, '.' free, ' ' unknown, 'R' robot):\n%s", cell_mm,
                 ascii_preview(core.map(), mapping::Point2{f.x_m, f.y_m}).c_str());
    std::fprintf(out, "\nspeed-up: %.0fx real time (%.1f s simulated in %.2f s wall, %.2f s CPU: %.0fx per CPU second)%s\n",
                 wall_s > 0.0 ? r.now_s() / wall_s : 0.0, r.now_s(), wall_s, cpu_s,
                 cpu_s > 0.0 ? r.now_s() / cpu_s : 0.0,
                 s.out_dir.empty() ? "" : ("; outputs in " + s.out_dir + "/, report " + report_url(s.out_dir)).c_str());
    std::fflush(out);
  }
  linger_live_view(live.get(), s.http_linger_s, err);
  return rc;
}

}  // namespace hm::sim
