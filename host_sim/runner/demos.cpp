// handymap-sim --demo square / landmark (see session.hpp): the firmware against a scripted peer in
// a small open room, through the common step loop.
#include <algorithm>
#include <cmath>

#include "hm/app/app.hpp"
#include "hm/sim/peers.hpp"
#include "hm/sim/run_loop.hpp"
#include "hm/sim/run_pipeline.hpp"
#include "hm/sim/session.hpp"

namespace hm::sim {
namespace {

using geo::kPi;

/// A small open room (walls two cells thick) for the demos.
World open_room(double size_m, double res_m, const Pose2& start, std::vector<TapeLine> tapes) {
  const int n = static_cast<int>(std::lround(size_m / res_m));
  std::vector<int16_t> cells(static_cast<size_t>(n) * static_cast<size_t>(n), kCellFree);
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      if (x < 2 || y < 2 || x >= n - 2 || y >= n - 2)
        cells[static_cast<size_t>(y * n + x)] = kCellOccupied;
    }
  }
  World w(n, n, res_m, Pose2{}, std::move(cells));
  w.set_start(start);
  w.set_tapes(std::move(tapes));
  return w;
}

/// Loop options of a demo: no trajectory, stop at @p max_s.
LoopOptions demo_loop(double max_s) {
  LoopOptions lo;
  lo.max_sim_s = max_s;
  lo.trajectory_period_s = 0.0;
  return lo;
}

/// How long a condition has held: a demo's manoeuvre is over once the firmware has finished it
/// and the motors have been off for 0.5 s.
struct Settled {
  double since_s = -1.0;  ///< when the condition last became true (-1 = it does not hold)

  /// Updates with the condition at @p now_s (simulated s); true once it has held for 0.5 s.
  bool update(bool finished, double now_s) {
    const app::AppStatus& st = app::app_status();
    if (!finished || st.motors.left_duty != 0 || st.motors.right_duty != 0) {
      since_s = -1.0;
      return false;
    }
    if (since_s < 0.0) since_s = now_s;
    return now_s - since_s >= 0.5;
  }
};

/// Runs the firmware against a scripted peer until every waypoint is reached and the motors have
/// been off for 0.5 s (true), or max_s (false). Calls on_step after every step.
template <typename F>
bool drive_waypoints(Runner& r, CommandPeer& peer, size_t n_points, double max_s, F on_step) {
  r.set_peer(&peer);
  Settled settled;
  LoopHooks hooks;
  hooks.done = [&](double now_s) {
    on_step();
    const app::AppStatus& st = app::app_status();
    return settled.update(st.waypoint_count == n_points && st.waypoint_index == st.waypoint_count,
                          now_s);
  };
  return run_loop(r, demo_loop(max_s), hooks).reason == StopReason::Done;
}

void zero_errors(RobotConfig& robot) {
  robot.drive.left_diameter_error = 0.0;
  robot.drive.right_diameter_error = 0.0;
  robot.drive.base_width_error = 0.0;
  robot.drive.slip_sigma_sqrt_m = 0.0;
}

RunnerOptions demo_runner(uint64_t seed) {
  RunnerOptions ro;
  ro.seed = seed;
  ro.record = false;
  return ro;
}

/// The firmware's own Mode Square (straight 914 mm / turn 90 deg segments, ends facing the start
/// heading), when this firmware build accepts it: true with @p completed set, else false.
bool run_mode_square(Runner& r, bool& completed) {
  CommandPeer peer(proto::RobotMode::Square, {});
  r.set_peer(&peer);
  bool started = false;
  Settled settled;
  LoopHooks hooks;
  hooks.done = [&](double now_s) {
    const bool square =
        app::app_status().robot_mode == static_cast<uint8_t>(proto::RobotMode::Square);
    started = started || square;
    if (!started && now_s > 1.0) return true;  // Mode Square refused: fall back to waypoints
    return settled.update(started && !square, now_s);
  };
  run_loop(r, demo_loop(120.0), hooks);
  completed = settled.since_s >= 0.0;
  return started;
}

}  // namespace

SquareResult run_square_demo(RobotConfig robot, uint64_t seed, bool zero_errs) {
  if (zero_errs) zero_errors(robot);
  adapt_drive_to_firmware(robot);
  const World world = open_room(4.0, 0.02, Pose2{2.0, 2.0, 0.0}, {});
  SquareResult res;
  auto finish = [&](Runner& r, double final_heading_rad) {
    res.sim_s = r.now_s();
    const Pose2 truth = r.true_pose_map();
    const Pose2 fw = r.firmware_pose();
    res.error_m = std::hypot(truth.x_m, truth.y_m);
    res.heading_error_deg = geo::wrap_rad(truth.theta_rad - final_heading_rad) * 180.0 / kPi;
    res.firmware_error_m = std::hypot(fw.x_m, fw.y_m);
    res.odometry_error_m = geo::distance_m(fw, truth);
    res.distance_m = r.robot()->body.distance_m();
    res.collisions = r.robot()->body.collisions();
  };
  {
    Runner r(world, robot, demo_runner(seed));
    if (run_mode_square(r, res.completed)) {
      res.method = "firmware Mode Square";
      finish(r, 0.0);
      return res;
    }
  }
  Runner r(world, robot, demo_runner(seed));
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
  std::vector<TapeLine> tapes = {{1.5, 0.6, 1.5, 4.4, kTape},
                                 {3.5, 0.6, 3.5, 4.4, kTape},
                                 {0.6, 1.5, 4.4, 1.5, kTape},
                                 {0.6, 3.5, 4.4, 3.5, kTape}};
  const World world = open_room(5.0, 0.02, Pose2{1.0, 1.0, 0.0}, tapes);
  Runner r(world, robot, demo_runner(seed));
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
    const double e = geo::distance_m(r.firmware_pose(), r.true_pose_map());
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
  res.final_error_m = geo::distance_m(r.firmware_pose(), r.true_pose_map());
  return res;
}

int run_demo(const SimSettings& s, std::FILE* out, std::FILE* err) {
  RobotConfig robot;
  std::string note;
  if (const int rc = load_robot_for_firmware(s.robot, "handymap-sim", robot, note, err);
      rc != kExitOk)
    return rc;
  bool ok = true;
  if (s.demo == "square") {
    std::fprintf(out, "square demo: robot '%s', 4 x (914 mm forward, 90 deg turn), seed %llu\n",
                 robot.name.c_str(), static_cast<unsigned long long>(s.seed));
    for (int pass = 0; pass < 2; ++pass) {
      const SquareResult r = run_square_demo(robot, s.seed, pass == 0);
      ok = ok && r.completed;
      std::fprintf(
          out,
          "  %-34s return-to-start error %5.1f mm, heading error %+5.1f deg, firmware believes "
          "%5.1f mm (odometry error %5.1f mm), %.1f s, %u collisions, via %s%s\n",
          pass == 0 ? "no slip, no systematic error:" : "preset slip and wheel errors:",
          r.error_m * 1e3, r.heading_error_deg, r.firmware_error_m * 1e3, r.odometry_error_m * 1e3,
          r.sim_s, r.collisions, r.method.c_str(), r.completed ? "" : " (NOT COMPLETED)");
    }
    return ok ? kExitOk : kExitRuntime;
  }
  std::fprintf(out,
               "landmark demo: robot '%s' + ground sensor, 2 laps of a 3 m square crossing 4 tape "
               "lines,\n  both wheels 3 %% larger than the firmware believes (a distance error the "
               "tape lines can fix), seed %llu\n",
               robot.name.c_str(), static_cast<unsigned long long>(s.seed));
  for (int pass = 0; pass < 2; ++pass) {
    const LandmarkResult r = run_landmark_demo(robot, s.seed, pass == 1);
    ok = ok && r.completed;
    std::fprintf(
        out,
        "  %-22s %u corrections (%u rejected), pose error max %5.1f mm, final %5.1f mm, %.1f s%s\n",
        pass == 0 ? "without landmarks:" : "with landmarks:", r.fixes, r.rejects,
        r.max_error_m * 1e3, r.final_error_m * 1e3, r.sim_s, r.completed ? "" : " (NOT COMPLETED)");
    for (const LandmarkFix& f : r.fix_log) {
      std::fprintf(out, "    t=%6.2f s crossing: pose error %5.1f mm -> %5.1f mm\n", f.t_s,
                   f.error_before_m * 1e3, f.error_after_m * 1e3);
    }
  }
  return ok ? kExitOk : kExitRuntime;
}

}  // namespace hm::sim
