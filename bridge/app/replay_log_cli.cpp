#include "replay_log_cli.hpp"

#include <cmath>
#include <cstdio>
#include <vector>

#include "hm/bridge/fusion/wheel_gyro_log.hpp"
#include "hm/bridge/live/report_html.hpp"
#include "hm/bridge/mapping/export.hpp"
#include "hm/bridge/mapping/range_log.hpp"

namespace {

void log_line(const std::string& s) {
  std::fprintf(stderr, "handymap-bridge: %s\n", s.c_str());
}

}  // namespace

int replay_log(const std::string& path, const std::string& out_dir, double cell_mm,
               double sonar_noise_frac) {
  hm::mapping::RangeLog log;
  std::string error;
  if (!hm::mapping::read_range_log(path, log, error)) {
    log_line("--replay-log: " + error);
    return 2;
  }
  hm::mapping::MapConfig map_cfg = hm::mapping::range_log_map_config(log, cell_mm / 1000.0);
  map_cfg.sonar.range_sigma_frac = sonar_noise_frac;
  hm::mapping::GlobalMap map(map_cfg);
  log_line("replaying " + std::to_string(log.rows.size()) + " rows of " +
           std::to_string(log.mounts.size()) + " sonars from " + path);
  // A log with a gyro column holds wheel odometry: fused with the gyro as in a live run.
  hm::fusion::WheelGyroFusion fused;
  if (log.has_gyro) {
    std::vector<hm::fusion::WheelGyroRow> rows;
    rows.reserve(log.rows.size());
    for (const hm::mapping::RangeLogRow& r : log.rows) {
      rows.push_back(
          {r.t_s, r.pose, r.gyro_z_rad_s, log.has_counts, r.enc_left_counts, r.enc_right_counts});
    }
    fused = hm::fusion::fuse_wheel_gyro(rows);
  }
  const hm::mapping::RangeLogReplayStats st =
      hm::mapping::replay_range_log(log, map, log.has_gyro ? &fused.poses : nullptr);
  nlohmann::ordered_json rep = hm::mapping::range_log_report(path, log, st, map);
  if (log.has_gyro) {
    const hm::geo::Pose2 wheels = hm::geo::relative(log.rows.front().pose, log.rows.back().pose);
    rep["pose_source"] = "wheel odometry and gyro, fused by the bridge's EKF";
    rep["fusion"] = {{"gyro_samples", fused.gyro_samples},
                     {"rest_intervals", fused.rest_intervals},
                     {"gyro_gated_intervals", fused.gyro_gated},
                     {"gyro_bias_rad_s", fused.gyro_bias_rad_s},
                     {"wheels_only_end_from_start_m", std::hypot(wheels.x_m, wheels.y_m)}};
  } else {
    rep["pose_source"] = "the log's poses";
  }
  hm::mapping::IoResult r = hm::mapping::export_run(
      map, out_dir, {hm::mapping::estimated_trajectory(st.trajectory)}, nullptr, rep);
  if (r.ok) r = hm::live::write_report_html(out_dir, rep);
  if (!r.ok) {
    log_line("export: " + r.error);
    return 5;
  }
  log_line("replayed " + std::to_string(st.readings) + " readings (" + std::to_string(st.echoes) +
           " echoes), " + rep["known_cells"].dump() + " cells known; map and report in " + out_dir +
           "/");
  return 0;
}
