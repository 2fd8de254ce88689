// handymap-live-demo: a small synthetic exploration served on the live view, for trying the page
// and for the browser test without the firmware simulator. A disc robot with a ring of eight
// sonars explores a generated 6 m x 4 m room (walls, a partition with a doorway, boxes) using the
// bridge's own GlobalMap and FrontierExplorer; the sonar is an ideal cone (nearest surface over
// five rays, 1 cm noise). The "estimate" is odometry with a 3 % distance error pulled towards the
// truth each step (a stand-in for the EKF), so both trajectories show. With --out DIR it writes the
// bridge's export files plus report.json and report.html at the end.
//
// Exit codes: 0 ok, 1 runtime error (server could not start, export failed), 2 bad arguments.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "hm/bridge/live/live_server.hpp"
#include "hm/bridge/live/live_view.hpp"
#include "hm/bridge/live/report_html.hpp"
#include "hm/bridge/mapping/accuracy.hpp"
#include "hm/bridge/mapping/explorer.hpp"
#include "hm/bridge/mapping/export.hpp"
#include "hm/bridge/mapping/global_map.hpp"

namespace {

using hm::mapping::Point2;
using hm::mapping::Pose2;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

/// Axis-aligned solid box, world metres.
struct Box {
  double x0, y0, x1, y1;
};

/// The room: outer walls of 6 x 4 m (inner faces), a partition at x = 3.5 m with a 1.2 m doorway,
/// and three boxes.
std::vector<Box> make_world() {
  return {
      {-0.1, -0.1, 6.1, 0.0}, {-0.1, 4.0, 6.1, 4.1}, {-0.1, 0.0, 0.0, 4.0},
      {6.0, 0.0, 6.1, 4.0},   {3.5, 0.0, 3.6, 1.4},  {3.5, 2.6, 3.6, 4.0},
      {1.2, 2.6, 1.9, 3.1},   {2.3, 0.8, 2.7, 1.3},  {4.6, 1.2, 5.2, 1.6},
  };
}

/// Distance along the ray from (x, y) with heading th to the first box face, or +inf.
double ray_hit_m(const std::vector<Box>& world, double x, double y, double th) {
  const double dx = std::cos(th);
  const double dy = std::sin(th);
  double best = INFINITY;
  for (const Box& b : world) {
    double t0 = 0.0;
    double t1 = INFINITY;
    const double lo[2] = {b.x0, b.y0};
    const double hi[2] = {b.x1, b.y1};
    const double o[2] = {x, y};
    const double d[2] = {dx, dy};
    bool miss = false;
    for (int a = 0; a < 2 && !miss; ++a) {
      if (std::fabs(d[a]) < 1e-12) {
        miss = o[a] < lo[a] || o[a] > hi[a];
        continue;
      }
      double ta = (lo[a] - o[a]) / d[a];
      double tb = (hi[a] - o[a]) / d[a];
      if (ta > tb) {
        std::swap(ta, tb);
      }
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      miss = t0 > t1;
    }
    if (!miss) {
      best = std::min(best, t0);
    }
  }
  return best;
}

/// True when a disc of radius r_m at (x, y) overlaps a box.
bool collides(const std::vector<Box>& world, double x, double y, double r_m) {
  for (const Box& b : world) {
    const double cx = std::clamp(x, b.x0, b.x1);
    const double cy = std::clamp(y, b.y0, b.y1);
    if (std::hypot(x - cx, y - cy) < r_m) {
      return true;
    }
  }
  return false;
}

/// Ground truth on a 1 cm grid for the accuracy figures.
hm::mapping::TruthGrid make_truth(const std::vector<Box>& world) {
  hm::mapping::TruthGrid t;
  t.resolution_m = 0.01;
  t.origin_x_m = -0.2;
  t.origin_y_m = -0.2;
  t.width = 640;
  t.height = 440;
  t.cells.assign(size_t(t.width) * size_t(t.height), uint8_t(hm::mapping::CellClass::Free));
  for (int32_t j = 0; j < t.height; ++j) {
    for (int32_t i = 0; i < t.width; ++i) {
      const double x = t.origin_x_m + (i + 0.5) * t.resolution_m;
      const double y = t.origin_y_m + (j + 0.5) * t.resolution_m;
      const bool outside = x < -0.1 || y < -0.1 || x > 6.1 || y > 4.1;
      bool solid = false;
      for (const Box& b : world) {
        solid = solid || (x >= b.x0 && x <= b.x1 && y >= b.y0 && y <= b.y1);
      }
      if (outside) {
        t.cells[size_t(j) * size_t(t.width) + size_t(i)] = uint8_t(hm::mapping::CellClass::Unknown);
      } else if (solid) {
        t.cells[size_t(j) * size_t(t.width) + size_t(i)] =
            uint8_t(hm::mapping::CellClass::Occupied);
      }
    }
  }
  return t;
}

using hm::geo::wrap_rad;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"handymap-live-demo: synthetic exploration on the HandyMap live view"};
  int port = 8080;
  std::string host = "127.0.0.1";
  double sim_s = 120.0;
  double speed = 1.0;
  double linger_s = 0.0;
  std::string out_dir;
  std::string web_dir;
  unsigned seed = 1;
  app.add_option("--http", port, "HTTP port (0 = any free port)")->check(CLI::Range(0, 65535));
  app.add_option("--host", host, "bind address (default loopback)");
  app.add_option("--seconds", sim_s, "simulated seconds to explore")->check(CLI::PositiveNumber);
  app.add_option("--speed", speed, "simulated seconds per wall-clock second")
      ->check(CLI::PositiveNumber);
  app.add_option("--linger", linger_s,
                 "wall seconds to keep serving after the run (-1 = until Ctrl-C)");
  app.add_option("--out", out_dir, "write map files, report.json and report.html here at the end");
  app.add_option("--web-dir", web_dir,
                 "serve the page from this folder instead of the embedded copy");
  app.add_option("--seed", seed, "sonar noise seed");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  hm::live::LiveView view;
  hm::live::LiveServerConfig scfg;
  scfg.host = host;
  scfg.port = port;
  scfg.web_dir = web_dir;
  hm::live::LiveServer server(view, scfg);
  std::string error;
  if (!server.start(&error)) {
    std::fprintf(stderr, "handymap-live-demo: %s\n", error.c_str());
    return 1;
  }
  std::printf("handymap-live-demo: live view at %s\n", server.url().c_str());
  std::fflush(stdout);

  const std::vector<Box> world = make_world();
  hm::mapping::GlobalMap map;
  hm::mapping::FrontierExplorer explorer;
  std::vector<hm::mapping::SonarMount> mounts;
  for (int i = 0; i < 8; ++i) {
    const double a = i * M_PI / 4.0;
    mounts.push_back({0.09 * std::cos(a), 0.09 * std::sin(a), a, 0.2618});
  }
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise_m(0.0, 0.01);

  const double dt_s = 0.05;
  const double robot_r_m = 0.12;
  Pose2 truth{0.8, 0.8, 0.3};
  Pose2 est = truth;
  std::vector<Point2> truth_traj{{truth.x_m, truth.y_m}};
  std::vector<Point2> est_traj{{est.x_m, est.y_m}};
  std::vector<Point2> path;
  double next_plan_s = 0.0;
  bool has_heading = false;  // the plan's final heading is still to be turned to
  double heading_rad = 0.0;
  double distance_m = 0.0;
  uint64_t readings = 0;
  uint64_t echoes = 0;
  uint64_t plans = 0;
  uint64_t bumps = 0;
  std::string reason = "exploring";
  bool done = false;
  const auto wall0 = std::chrono::steady_clock::now();
  double t_s = 0.0;

  for (; t_s < sim_s && !done && g_stop == 0; t_s += dt_s) {
    // sonar ring: nearest surface over five rays across each cone
    for (const hm::mapping::SonarMount& m : mounts) {
      const hm::mapping::SonarReading at_truth = hm::mapping::make_reading(truth, m, 0.0, true);
      double range_m = INFINITY;
      for (int k = -2; k <= 2; ++k) {
        range_m = std::min(range_m, ray_hit_m(world, at_truth.x_m, at_truth.y_m,
                                              at_truth.theta_rad + k * m.half_angle_rad / 2.0));
      }
      const bool echo = range_m < 4.0;
      range_m = echo ? std::max(0.03, range_m + noise_m(rng)) : 0.0;
      map.integrate_sonar(hm::mapping::make_reading(est, m, range_m, echo));
      ++readings;
      echoes += echo ? 1U : 0U;
      // HIMM-style counts along the beam axis: +3 at the echo cell, -1 on the way (0..14)
      const hm::mapping::SonarReading r = hm::mapping::make_reading(est, m, range_m, echo);
      const double reach_m = echo ? range_m : 2.0;
      for (double s = 0.0; s < reach_m; s += map.resolution_m()) {
        const hm::mapping::Cell c =
            map.cell_of(r.x_m + s * std::cos(r.theta_rad), r.y_m + s * std::sin(r.theta_rad));
        const int k = std::max(0, int(map.count_code(c)) - 1);
        map.set_count_code(c, uint8_t(std::max(0, k - 1) + 1));
      }
      if (echo) {
        const hm::mapping::Cell c = map.cell_of(r.x_m + range_m * std::cos(r.theta_rad),
                                                r.y_m + range_m * std::sin(r.theta_rad));
        const int k = std::max(0, int(map.count_code(c)) - 1);
        map.set_count_code(c, uint8_t(std::min(14, k + 3) + 1));
      }
    }
    // planning
    // Once per second, as the bridge plans: the explorer's sweeps and final headings need the
    // robot to turn in between (planning every step would count unturned sweeps as done).
    if (t_s >= next_plan_s) {
      const hm::mapping::ExploreStep step = explorer.step(map, est);
      ++plans;
      next_plan_s = t_s + 1.0;
      reason = step.reason;
      has_heading = !step.done && step.has_final_heading;
      heading_rad = step.final_heading_rad;
      if (step.done) {
        done = true;
        path.clear();
      } else {
        path = step.waypoints;
      }
    }
    // motion: turn towards the next waypoint, then drive
    double v_m_s = 0.0;
    double w_rad_s = 0.0;
    while (!path.empty() &&
           std::hypot(path.front().x_m - est.x_m, path.front().y_m - est.y_m) < 0.08) {
      path.erase(path.begin());
    }
    if (!path.empty()) {
      const double err = wrap_rad(
          std::atan2(path.front().y_m - est.y_m, path.front().x_m - est.x_m) - est.theta_rad);
      w_rad_s = std::clamp(2.5 * err, -1.5, 1.5);
      v_m_s = std::fabs(err) > 0.5 ? 0.0 : 0.35 * std::cos(err);
    } else if (has_heading) {  // at the goal: turn in place to the final heading
      const double err = wrap_rad(heading_rad - est.theta_rad);
      w_rad_s = std::clamp(2.5 * err, -1.5, 1.5);
      if (std::fabs(err) < 0.05) has_heading = false;
    }
    Pose2 next = truth;
    next.theta_rad = wrap_rad(truth.theta_rad + w_rad_s * dt_s);
    next.x_m += v_m_s * dt_s * std::cos(next.theta_rad);
    next.y_m += v_m_s * dt_s * std::sin(next.theta_rad);
    if (collides(world, next.x_m, next.y_m, robot_r_m)) {
      next.x_m = truth.x_m;
      next.y_m = truth.y_m;
      ++bumps;
      path.clear();
    }
    const double moved_m = std::hypot(next.x_m - truth.x_m, next.y_m - truth.y_m);
    distance_m += moved_m;
    // odometry with a 3 % distance error, pulled 2 % of the way towards the truth each step
    est.theta_rad = wrap_rad(est.theta_rad + wrap_rad(next.theta_rad - truth.theta_rad));
    est.x_m += 1.03 * moved_m * std::cos(est.theta_rad);
    est.y_m += 1.03 * moved_m * std::sin(est.theta_rad);
    truth = next;
    est.x_m += 0.02 * (truth.x_m - est.x_m);
    est.y_m += 0.02 * (truth.y_m - est.y_m);
    if (std::hypot(truth.x_m - truth_traj.back().x_m, truth.y_m - truth_traj.back().y_m) > 0.02) {
      truth_traj.push_back({truth.x_m, truth.y_m});
      est_traj.push_back({est.x_m, est.y_m});
    }

    if (view.publish_due()) {
      view.publish_map(map);
      view.publish_pose(est, &truth);
      view.publish_frontiers(explorer.frontiers());
      view.publish_path(path);
      view.publish_stats(nlohmann::ordered_json{{"source", "handymap-live-demo (synthetic)"},
                                                {"sim_s", std::round(t_s * 10.0) / 10.0},
                                                {"sonar_readings", readings},
                                                {"echoes", echoes},
                                                {"plans", plans},
                                                {"bumps", bumps},
                                                {"distance_m", distance_m},
                                                {"frontiers", explorer.frontiers().size()},
                                                {"explorer", reason},
                                                {"live_clients", view.subscriber_count()}});
      // the page's time plots: known cells (added by the view) and the estimate's error
      view.publish_sample(t_s,
                          {{"pose_error_m", std::hypot(truth.x_m - est.x_m, truth.y_m - est.y_m)}});
    }
    // pace: simulated time runs speed times faster than the wall clock
    const auto due = wall0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                 std::chrono::duration<double>((t_s + dt_s) / speed));
    std::this_thread::sleep_until(due);
  }
  view.publish_map(map);
  view.publish_pose(est, &truth);
  view.publish_frontiers(explorer.frontiers());
  view.publish_path({});
  std::printf("handymap-live-demo: %s after %.1f s simulated, %.2f m driven, %zu known cells\n",
              done ? "exploration done" : "stopped", t_s, distance_m, view.known_cells());
  std::fflush(stdout);

  int rc = 0;
  if (!out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    const hm::mapping::AccuracyResult acc =
        hm::mapping::score_map(map, make_truth(world), {0.8, 0.8});
    hm::mapping::IoResult r = hm::mapping::export_all(
        map, out_dir,
        {hm::mapping::true_trajectory(truth_traj), hm::mapping::estimated_trajectory(est_traj)});
    hm::mapping::JsonReport report;
    report.set("source", "handymap-live-demo");
    report.set("sim_s", t_s);
    report.set("done", done);
    report.set("distance_m", distance_m);
    report.set("accuracy", {{"coverage", acc.coverage},
                            {"accuracy", acc.accuracy},
                            {"occupied_recall", acc.occupied_recall},
                            {"occupied_precision", acc.occupied_precision},
                            {"walls_as_free", acc.walls_as_free}});
    report.set("sonar_readings", readings);
    if (r.ok) {
      r = report.write(out_dir + "/report.json");
    }
    if (r.ok) {
      r = hm::live::write_report_html(out_dir, report.json());
    }
    if (!r.ok) {
      std::fprintf(stderr, "handymap-live-demo: %s\n", r.error.c_str());
      rc = 1;
    } else {
      std::printf("handymap-live-demo: wrote %s/report.html (coverage %.1f %%, accuracy %.1f %%)\n",
                  out_dir.c_str(), acc.coverage * 100.0, acc.accuracy * 100.0);
    }
  }
  const auto linger_end = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(std::max(0.0, linger_s)));
  while (g_stop == 0 && (linger_s < 0.0 || std::chrono::steady_clock::now() < linger_end)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  server.stop();
  return rc;
}
