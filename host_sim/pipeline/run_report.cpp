// The report and outputs of a run (see run_report.hpp).
#include "hm/sim/run_report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "hm/bridge/live/report_html.hpp"
#include "hm/bridge/mapping/export.hpp"
#include "hm/sim/run_outputs.hpp"

namespace hm::sim {
namespace {

nlohmann::ordered_json pose_json(const Pose2& p) {
  return {p.x_m, p.y_m, p.theta_rad};
}

nlohmann::ordered_json fault_json(const FaultPeer& f, double rate) {
  auto dir = [](const FaultCounters& c) {
    return nlohmann::ordered_json{{"bytes_in", c.bytes_in}, {"dropped", c.dropped},
                                  {"flipped", c.flipped},   {"duplicated", c.duplicated},
                                  {"inserted", c.inserted}, {"faults", c.faults()}};
  };
  return {{"rate_per_byte", rate}, {"to_bridge", dir(f.up())}, {"to_firmware", dir(f.down())}};
}

double ratio(double num, double den) {
  return den > 0.0 ? num / den : 0.0;
}

/// The true map pose at t_s, interpolated between the samples around it (heading along the
/// shorter turn); false when t_s is outside the samples.
bool true_pose_at(const std::vector<TrajectorySample>& samples, double t_s, Pose2& out) {
  auto it = std::lower_bound(samples.begin(), samples.end(), t_s,
                             [](const TrajectorySample& a, double v) { return a.t_s < v; });
  if (it == samples.end() || (it == samples.begin() && it->t_s > t_s)) return false;
  if (it->t_s == t_s || it == samples.begin()) {
    out = it->true_map;
    return true;
  }
  const TrajectorySample& a = *std::prev(it);
  const TrajectorySample& b = *it;
  const double f = (t_s - a.t_s) / (b.t_s - a.t_s);
  out.x_m = a.true_map.x_m + f * (b.true_map.x_m - a.true_map.x_m);
  out.y_m = a.true_map.y_m + f * (b.true_map.y_m - a.true_map.y_m);
  out.theta_rad = geo::wrap_rad(a.true_map.theta_rad +
                                f * geo::wrap_rad(b.true_map.theta_rad - a.true_map.theta_rad));
  return true;
}

/// The same errors with each estimate scored against the truth of its own time (the fused pose
/// is the last Telemetry's, up to a Telemetry period and the link latency old: a robot turning at
/// 3 rad/s has turned 20-40 deg since). ate_at_stamp_rms_m, heading_at_stamp_rms_deg and
/// heading_at_stamp_max_deg separate the estimator's error from that latency.
void add_error_at_stamp(const std::vector<TrajectorySample>& samples, nlohmann::ordered_json& rep) {
  double sum_pos_m2 = 0.0, sum_head_rad2 = 0.0, max_head_rad = 0.0;
  size_t n = 0;
  for (const TrajectorySample& s : samples) {
    Pose2 truth;
    if (!s.has_estimate || s.estimate_stamp_s < 0.0 ||
        !true_pose_at(samples, s.estimate_stamp_s, truth))
      continue;
    const double e_m = geo::distance_m(s.estimate, truth);
    const double h_rad = std::fabs(geo::wrap_rad(s.estimate.theta_rad - truth.theta_rad));
    sum_pos_m2 += e_m * e_m;
    sum_head_rad2 += h_rad * h_rad;
    max_head_rad = std::max(max_head_rad, h_rad);
    ++n;
  }
  if (n == 0) return;
  const double inv_n = 1.0 / static_cast<double>(n);
  rep["ate_at_stamp_rms_m"] = std::sqrt(sum_pos_m2 * inv_n);
  rep["heading_at_stamp_rms_deg"] = std::sqrt(sum_head_rad2 * inv_n) * geo::kRadToDeg;
  rep["heading_at_stamp_max_deg"] = max_head_rad * geo::kRadToDeg;
}

/// Absolute trajectory error of the estimate against the truth over the samples that have both
/// (every 0.1 simulated s): RMS and largest position error (m) and heading error (deg).
void add_trajectory_error(const std::vector<TrajectorySample>& samples,
                          nlohmann::ordered_json& rep) {
  double sum_pos_m2 = 0.0, max_pos_m = 0.0, sum_head_rad2 = 0.0, max_head_rad = 0.0, max_at_s = 0.0;
  size_t n = 0;
  for (const TrajectorySample& s : samples) {
    if (!s.has_estimate) continue;
    const double e_m = geo::distance_m(s.estimate, s.true_map);
    const double h_rad = std::fabs(geo::wrap_rad(s.estimate.theta_rad - s.true_map.theta_rad));
    sum_pos_m2 += e_m * e_m;
    sum_head_rad2 += h_rad * h_rad;
    if (e_m > max_pos_m) {
      max_pos_m = e_m;
      max_at_s = s.t_s;
    }
    max_head_rad = std::max(max_head_rad, h_rad);
    ++n;
  }
  if (n == 0) return;
  const double inv_n = 1.0 / static_cast<double>(n);
  add_error_at_stamp(samples, rep);
  rep["ate_rms_m"] = std::sqrt(sum_pos_m2 * inv_n);
  rep["max_estimate_error_m"] = max_pos_m;
  rep["max_estimate_error_at_s"] = max_at_s;
  rep["heading_rms_deg"] = std::sqrt(sum_head_rad2 * inv_n) * geo::kRadToDeg;
  rep["heading_max_deg"] = max_head_rad * geo::kRadToDeg;
  rep["ate_samples"] = n;
}

void add_map_scores(const link::BridgeCore& core, const mapping::TruthGrid& truth,
                    nlohmann::ordered_json& rep) {
  const mapping::AccuracyResult a =
      mapping::score_map(core.map(), truth, mapping::Point2{0.0, 0.0});
  rep["coverage"] = a.coverage;
  rep["accuracy"] = a.accuracy;
  rep["occupied_recall"] = a.occupied_recall;
  rep["occupied_precision"] = a.occupied_precision;
  rep["walls_as_free"] = a.walls_as_free;
  rep["observable_free_cells"] = a.observable_free;
  // The free floor the robot could see, m^2: issue 15's time budget is 10 s per square metre.
  rep["observable_free_m2"] =
      static_cast<double>(a.observable_free) * truth.resolution_m * truth.resolution_m;
  rep["observable_occupied_cells"] = a.observable_occupied;
  rep["estimated_occupied_cells"] = a.estimated_occupied;
  // The firmware's HIMM map as the bridge assembled it (counts.pgm), by the same metric.
  const mapping::AccuracyResult c =
      mapping::score_counts(core.map(), truth, mapping::Point2{0.0, 0.0});
  rep["counts_layer"] = {{"coverage", c.coverage},
                         {"accuracy", c.accuracy},
                         {"occupied_recall", c.occupied_recall},
                         {"occupied_precision", c.occupied_precision},
                         {"walls_as_free", c.walls_as_free},
                         {"estimated_occupied_cells", c.estimated_occupied}};
}

/// window.pgm against the firmware's own RAM: the bridge's mirror of the board's window, built
/// from GridDeltas alone, holds what the board holds (issue 16's "dump the map from the board").
void add_window_check(const link::BridgeCore& core, const FirmwareTarget& t,
                      nlohmann::ordered_json& rep) {
  int16_t ox = 0;
  int16_t oy = 0;
  uint8_t w = 0;
  uint8_t h = 0;
  const link::WindowMirror& m = core.window();
  if (!m.valid() || !t.firmware_window(ox, oy, w, h)) return;
  uint32_t equal = 0;
  for (int32_t y = 0; y < m.height_cells(); ++y) {
    for (int32_t x = 0; x < m.width_cells(); ++x) {
      const uint8_t board = t.firmware_window_code(static_cast<int16_t>(m.origin_x_cells() + x),
                                                   static_cast<int16_t>(m.origin_y_cells() + y));
      equal += board == m.code(x, y) ? 1u : 0u;
    }
  }
  const uint32_t cells = uint32_t(m.width_cells()) * m.height_cells();
  rep["window_check"] = {{"board_origin_x_cells", ox},
                         {"board_origin_y_cells", oy},
                         {"board_w_cells", w},
                         {"board_h_cells", h},
                         {"same_origin", ox == m.origin_x_cells() && oy == m.origin_y_cells()},
                         {"cells", cells},
                         {"equal_cells", equal},
                         {"equal_fraction", cells > 0 ? double(equal) / cells : 0.0}};
}

/// The map of a pty run lives in handymap-bridge (its export has its own report.html): no image
/// here, and never a stale map.png left in the folder by an earlier run.
mapping::IoResult write_pty_report(const std::string& dir, const nlohmann::ordered_json& rep) {
  mapping::JsonReport jr;
  for (auto it = rep.begin(); it != rep.end(); ++it) jr.set(it.key(), it.value());
  mapping::IoResult w = jr.write(dir + "/report.json");
  if (!w.ok) return w;
  const std::string path = dir + "/report.html";
  std::ofstream html(path, std::ios::binary | std::ios::trunc);
  html << live::report_html(rep, "",
                            "HandyMap pty run report (the map is in handymap-bridge's export)");
  html.close();
  if (!html) w = mapping::IoResult{false, "cannot write " + path};
  return w;
}

}  // namespace

std::string speed_text(double r) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), r < 10.0 ? "%.2f" : "%.0f", r);
  return buf;
}

nlohmann::ordered_json build_report(const RunOutcome& o) {
  const FirmwareTarget& t = o.target;
  const SimRobot* rb = t.robot();
  nlohmann::ordered_json rep;
  rep["mode"] = o.plan.mode;
  rep["world"] = o.plan.world_path;
  rep["robot"] = o.plan.robot_name;
  rep["seed"] = o.plan.seed;
  if (o.core != nullptr) {
    rep["explore"] = o.plan.explore;
    rep["cell_mm"] = o.plan.cell_mm;
  }
  rep["stop_reason"] = stop_reason_name(o.loop.reason);
  rep["sim_time_s"] = t.now_s();
  rep["wall_time_s"] = o.loop.wall_s;
  rep["speedup"] = ratio(t.now_s(), o.loop.wall_s);
  rep["cpu_time_s"] = o.loop.cpu_s;
  rep["speedup_cpu"] = ratio(t.now_s(), o.loop.cpu_s);  // per second of this process's CPU time
  rep["distance_m"] =
      rb != nullptr ? rb->body.distance_m() : (o.core != nullptr ? o.core->distance_m() : 0.0);
  rep["collisions"] = rb != nullptr ? rb->body.collisions() : 0u;
  if (o.core != nullptr) {
    rep["exploration_done"] = o.core->exploration_done();
    rep["exploration_reason"] = o.core->exploration_reason();
    rep["bridge_linked"] = o.core->linked();
    if (o.truth != nullptr) add_map_scores(*o.core, *o.truth, rep);
    add_window_check(*o.core, t, rep);
    if (o.coverage != nullptr) {
      rep["time_to_90_s"] = o.coverage->time_to_90_s;  // -1: never reached
      rep["time_to_95_s"] = o.coverage->time_to_95_s;
      rep["coverage_curve"] = o.coverage->curve;
    }
  }
  if (rb != nullptr) {
    const Pose2 truth = o.target.frame().to_map(rb->body.pose());
    rep["true_pose"] = pose_json(truth);
    if (o.core != nullptr) {
      rep["estimate_error_m"] = geo::distance_m(o.core->fused_pose(), truth);
      rep["heading_error_deg"] =
          std::fabs(geo::wrap_rad(o.core->fused_pose().theta_rad - truth.theta_rad)) *
          geo::kRadToDeg;
      add_trajectory_error(o.loop.trajectory, rep);
    }
    rep["odometry_error_m"] = geo::distance_m(t.firmware_pose(), truth);
    // The fused pose is the last Telemetry's (up to a Telemetry period and the link latency old,
    // which a moving robot has driven on): scored against the truth of its own time too, with the
    // firmware's odometry of that time beside it.
    const std::vector<TrajectorySample>& tr = o.loop.trajectory;
    if (o.core != nullptr && !tr.empty() && o.core->fused_time_s() > 0.0) {
      const double stamp_s = o.core->fused_time_s();
      auto it = std::lower_bound(tr.begin(), tr.end(), stamp_s,
                                 [](const TrajectorySample& a, double v) { return a.t_s < v; });
      if (it == tr.end() || (it != tr.begin() && stamp_s - std::prev(it)->t_s < it->t_s - stamp_s))
        --it;
      rep["estimate_stamp_s"] = stamp_s;
      rep["estimate_error_at_stamp_m"] = geo::distance_m(o.core->fused_pose(), it->true_map);
      rep["odometry_error_at_stamp_m"] = geo::distance_m(it->firmware, it->true_map);
    }
  }
  t.add_report(rep, o.loop.wall_s);
  if (o.pty != nullptr) rep["bytes_dropped_unread"] = o.pty->bytes_dropped();
  if (o.faults != nullptr) rep["link_faults"] = fault_json(*o.faults, o.plan.link_fault_rate);
  if (!o.plan.notes.empty()) rep["notes"] = o.plan.notes;
  return rep;
}

nlohmann::ordered_json live_figures(const RunOutcome& o, bool score) {
  nlohmann::ordered_json j;
  j["sim_time_s"] = o.target.now_s();
  if (o.core != nullptr && o.truth != nullptr && score) add_map_scores(*o.core, *o.truth, j);
  if (const SimRobot* rb = o.target.robot()) {
    const Pose2 truth = o.target.frame().to_map(rb->body.pose());
    if (o.core != nullptr) j["estimate_error_m"] = geo::distance_m(o.core->fused_pose(), truth);
    j["odometry_error_m"] = geo::distance_m(o.target.firmware_pose(), truth);
  }
  return j;
}

int write_run_outputs(const RunOutcome& o, const nlohmann::ordered_json& rep, std::FILE* err) {
  const std::string& dir = o.settings.out_dir;
  const char* prog = o.plan.program.c_str();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    std::fprintf(err, "%s: %s: cannot create directory: %s\n", prog, dir.c_str(),
                 ec.message().c_str());
    return kExitRuntime;
  }
  std::string e = write_trajectory_csv(o.loop.trajectory, dir + "/trajectory.csv");
  if (e.empty() && o.target.recorded_log() != nullptr)
    e = write_sensor_log(*o.target.recorded_log(), dir + "/sensors.csv");
  if (!e.empty()) {
    std::fprintf(err, "%s: %s\n", prog, e.c_str());
    return kExitRuntime;
  }
  mapping::IoResult w;
  if (o.core != nullptr) {
    std::vector<mapping::Trajectory> extra;
    if (o.target.robot() != nullptr) {
      std::vector<mapping::Point2> pts;
      for (const TrajectorySample& s : o.loop.trajectory)
        pts.push_back(mapping::Point2{s.true_map.x_m, s.true_map.y_m});
      extra.push_back(mapping::true_trajectory(std::move(pts)));
    }
    w = o.core->export_to(dir, extra, rep);
    if (w.ok) w = live::write_report_html(dir);
  } else {
    w = write_pty_report(dir, rep);
  }
  if (!w.ok) {
    std::fprintf(err, "%s: %s\n", prog, w.error.c_str());
    return kExitRuntime;
  }
  return kExitOk;
}

void print_run_summary(const RunOutcome& o, const nlohmann::ordered_json& full, std::FILE* out) {
  nlohmann::ordered_json brief = full;
  brief.erase("link");
  std::fprintf(out, "%s\n", brief.dump(2).c_str());
  if (o.core != nullptr) {
    const Pose2 f = o.core->fused_pose();
    std::fprintf(out, "\nmap (%d mm cells; '#' occupied, '.' free, ' ' unknown, 'R' robot):\n%s",
                 o.plan.cell_mm,
                 ascii_preview(o.core->map(), mapping::Point2{f.x_m, f.y_m}).c_str());
  }
  const double sim_s = o.target.now_s(), wall_s = o.loop.wall_s, cpu_s = o.loop.cpu_s;
  const std::string& dir = o.settings.out_dir;
  std::fprintf(out,
               "\nspeed-up: %sx real time (%.1f s simulated in %.2f s wall, %.2f s CPU: %.0fx per "
               "CPU second)%s%s\n",
               speed_text(ratio(sim_s, wall_s)).c_str(), sim_s, wall_s, cpu_s, ratio(sim_s, cpu_s),
               o.target.summary_note(wall_s).c_str(),
               dir.empty() ? "" : ("; outputs in " + dir + "/, report " + report_url(dir)).c_str());
  std::fflush(out);
}

std::string progress_line(const RunOutcome& o, double busy_wall_s, double coverage) {
  const FirmwareTarget& t = o.target;
  const SimRobot* rb = t.robot();
  const double d =
      rb != nullptr ? rb->body.distance_m() : (o.core != nullptr ? o.core->distance_m() : 0.0);
  char buf[400];
  int n = std::snprintf(buf, sizeof(buf), "%s: t=%6.1f s sim, %5sx real time, %6.1f m driven%s",
                        o.plan.program.c_str(), t.now_s(),
                        speed_text(ratio(t.now_s(), busy_wall_s)).c_str(), d,
                        t.progress_note(busy_wall_s).c_str());
  if (o.core != nullptr && o.truth != nullptr) {
    if (std::isnan(coverage)) {
      coverage = mapping::score_map(o.core->map(), *o.truth, mapping::Point2{0.0, 0.0}).coverage;
    }
    n += std::snprintf(buf + n, sizeof(buf) - static_cast<size_t>(n), ", coverage %5.1f %%",
                       coverage * 100.0);
  }
  if (o.core != nullptr && o.core->explorer() != nullptr) {
    const auto* fe = dynamic_cast<const mapping::FrontierExplorer*>(o.core->explorer());
    std::snprintf(buf + n, sizeof(buf) - static_cast<size_t>(n), ", %zu frontiers left",
                  fe != nullptr ? fe->frontiers().size() : 0);
  }
  return buf;
}

}  // namespace hm::sim

// Rationale
// - One report for every program: a key means the same thing in handymap-sim's sim, replay and pty
//   runs and in handymap-avrsim's; a key is absent (not zero) where its source is (no bridge: no
//   map scores; no robot, as in a replay: no true pose).
// - estimate_error_m and odometry_error_m are position errors in the map frame, m, at the end.
// - The trajectory error (ate_rms_m, max_estimate_error_m, heading_rms_deg, heading_max_deg) is
//   the causal estimate's: the fused pose the bridge held at each sample, not a trajectory
//   smoothed afterwards by loop closure, so it says what the robot knew while it drove. No
//   alignment is fitted: the map frame is the firmware's start frame in both. The *_at_stamp
//   variants score each estimate against the truth of its own time instead (the latency out).
// - coverage ... walls_as_free score the bridge's log-odds layer (map.pgm); counts_layer holds the
//   same scores for the firmware's HIMM counts layer (counts.pgm, classes in global_map.hpp).
