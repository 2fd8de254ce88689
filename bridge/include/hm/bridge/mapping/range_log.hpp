/// @file
/// Recorded range logs (docs/log-format.md): a robot's poses and one range per sonar per row, as
/// the importers in tools/ write them from third-party data, turned into a map by the bridge's
/// sonar model (handymap-bridge --replay-log). Poses come from the log (exact or estimated by
/// the recording system); the map is built in the frame of the first pose (REP-105 style).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hm/bridge/mapping/global_map.hpp"
#include "hm/bridge/mapping/sonar_model.hpp"

namespace hm::mapping {

/// One row: the time, the robot's pose in the log's frame, and one range per sonar.
struct RangeLogRow {
  double t_s = 0.0;
  Pose2 pose;  ///< the pose; in a log with a gyro column, the wheels' dead reckoning
  std::vector<double> range_m;  ///< per sonar, metres; NaN = no echo
  std::vector<double> pan_rad;  ///< per swept sonar (in sonar order), radians CCW of its mount
  double gyro_z_rad_s = 0.0;    ///< yaw rate, mean since the previous row (logs with a gyro)
  int64_t enc_left_counts = 0;  ///< cumulative wheel encoder counts (logs with counts)
  int64_t enc_right_counts = 0;
};

/// A parsed log.
struct RangeLog {
  std::string source;              ///< "# source" header text (may be empty)
  std::vector<SonarMount> mounts;  ///< robot frame, in column order
  std::vector<bool> swept;         ///< per sonar: its bearing adds the row's pan angle
  double min_range_m = 0.02;       ///< readings shorter than this are ignored
  double max_range_m = 4.0;        ///< readings longer than this count as no echo
  /// A gyro_z_rad_s column: the poses are wheel odometry, to be fused with the gyro (the replay
  /// runs them through the live bridge's EKF).
  bool has_gyro = false;
  bool has_counts = false;        ///< enc_l, enc_r columns (with the gyro only)
  std::vector<RangeLogRow> rows;  ///< in time order
};

/// Reads path into out. Returns false with error set to "PATH:LINE: what" on the first problem
/// (no "# handymap-log 1" first line, a bad header, no sonar, a column count or a number that is
/// wrong, a time going backwards); out is then left empty.
bool read_range_log(const std::string& path, RangeLog& out, std::string& error);

/// What replay_range_log did.
struct RangeLogReplayStats {
  size_t rows = 0;
  size_t readings = 0;  ///< integrated (echoes and no-echoes)
  size_t echoes = 0;
  size_t no_echoes = 0;            ///< NaN or beyond max_range_m
  size_t too_short = 0;            ///< below min_range_m, ignored
  double path_m = 0.0;             ///< distance between consecutive poses
  std::vector<Point2> trajectory;  ///< the poses in the map frame (first pose = origin)
};

/// The map configuration for log: resolution_m (> 0) cells, the log's range limits, the default
/// sonar model otherwise.
MapConfig range_log_map_config(const RangeLog& log, double resolution_m);

/// Integrates every reading of log into map (made with range_log_map_config) at its row's pose,
/// expressed relative to the first row's pose, with each sonar's mount and cone. @p poses, when
/// given (one per row, in the log's frame), replaces the rows' own (the fused poses of a log with
/// a gyro column).
RangeLogReplayStats replay_range_log(const RangeLog& log, GlobalMap& map,
                                     const std::vector<Pose2>* poses = nullptr);

/// report.json of a replay: the log (path, source, frame, sonars, rows, duration, range limits),
/// what the replay did (st) and the map's resolution, known and occupied cells.
nlohmann::ordered_json range_log_report(const std::string& path, const RangeLog& log,
                                        const RangeLogReplayStats& st, const GlobalMap& map);

}  // namespace hm::mapping
