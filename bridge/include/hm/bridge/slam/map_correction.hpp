/// @file
/// MapCorrection: the bridge's map-based pose correction and loop closure (issue 13).
///   0. Readings enter the exported map at once, at their fused poses (ScanRegistration), as
///      without matching; the matcher keeps a second log-odds layer of its own, drawn at the
///      keyframes' poses, which never holds the readings of the stretch being matched.
///   1. Sonar batches (at their fused poses) are gathered into pseudo-scans (pseudo_scan.hpp).
///   2. Each pseudo-scan is matched against the map as it stood before its own readings
///      (scan_matcher.hpp); an accepted match enters the filter as a pose measurement with the
///      match's covariance (OdometryFusion::on_pose_measurement, gated by the filter too).
///   3. Its readings then enter the matcher's layer at the corrected anchor pose; it becomes a
///   keyframe
///      (keyframe_map.hpp): a node of the pose graph (pose_graph.hpp) with an odometry edge from
///      the previous keyframe and, when matched, an edge from the keyframe that owns the cells it
///      matched.
///   4. A match against cells owned by a keyframe far back along the path that moved the pose
///      noticeably is a loop closure: the graph is optimised, the log-odds layer re-rendered along
///      the corrected keyframes (both layers), and the current pose moved with the newest keyframe.
/// Every jump of the fused pose (a match, a loop closure) is reported through the jump callback
/// so the pose history of ScanRegistration follows.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "hm/bridge/fusion/odometry_fusion.hpp"
#include "hm/bridge/slam/keyframe_map.hpp"
#include "hm/bridge/slam/pose_graph.hpp"
#include "hm/bridge/slam/scan_matcher.hpp"

namespace hm::slam {

/// Tuning of MapCorrection (distances m, angles rad, times s).
struct SlamConfig {
  bool enabled = false;  ///< false: no matching (the map is drawn at the fused poses either way)
  /// Pseudo-scans of 3 m or half a turn (rationale in map_correction.cpp, stretch length).
  WindowConfig window = WindowConfig{3.0, geo::kPi, 30.0, 600};
  /// Matches are applied at any gain (rationale, gain).
  MatchConfig match = [] {
    MatchConfig m;
    m.min_gain = 0.0;
    return m;
  }();
  int32_t field_subdiv = 2;       ///< distance field cells per map cell
  double field_max_dist_m = 0.5;  ///< distance field truncation
  /// Cells enter the distance field from this probability up (at least the map's own threshold):
  /// an echo smears occupancy along its arc, and only cells confirmed by several readings are
  /// surfaces to match against.
  double field_min_prob = 0.85;
  /// Search half-widths: 3 sigma of the filter's position / heading uncertainty, clamped here.
  double search_xy_min_m = 0.15;
  double search_xy_max_m = 0.40;
  double search_theta_min_rad = 0.06;
  double search_theta_max_rad = 0.14;
  // Odometry edges between consecutive keyframes: variances per metre driven, per radian turned
  // and per second, and floors.
  double odom_var_xy_per_m = 4e-4;
  double odom_var_xy_floor_m2 = 2.5e-5;
  double odom_var_theta_per_m = 1e-4;
  double odom_var_theta_per_rad = 4e-4;
  double odom_var_theta_per_s = 4e-6;
  double odom_var_theta_floor_rad2 = 4e-6;
  // Loop closure.
  bool loop_closure = false;            ///< measured to hurt (docs/slam.md): off until it helps
  uint32_t loop_min_keyframes = 25;     ///< owner at least this many keyframes back ...
  double loop_min_path_m = 5.0;         ///< ... and this far back along the path
  size_t loop_min_cells = 6;            ///< matched cells owned by it
  double loop_trigger_m = 0.06;         ///< the match moved the pose at least this much ...
  double loop_trigger_rad = 0.026;      ///< ... or turned it this much
  uint32_t loop_min_gap_keyframes = 4;  ///< keyframes between two optimisations
  double loop_pose_var_m2 = 4e-4;       ///< variance of the loop's pose correction in the filter
  double loop_pose_var_rad2 = 1e-4;
};

/// Counters and timings (cumulative).
struct SlamCounters {
  uint64_t pseudo_scans = 0;
  uint64_t matches_tried = 0;
  uint64_t matches_applied = 0;
  uint64_t matches_partial = 0;  ///< applied with one direction unobserved (corridor)
  std::array<uint64_t, kMatchStatuses> refused{};  ///< by MatchStatus (index 0 unused)
  uint64_t refused_filter_gate = 0;                ///< accepted by the matcher, gated by the filter
  uint64_t loop_closures = 0;
  uint64_t optimisations = 0;
  uint64_t renders = 0;
  double match_ms_total = 0.0, match_ms_max = 0.0;
  double optimise_ms_total = 0.0, optimise_ms_max = 0.0;
  double render_ms_total = 0.0, render_ms_max = 0.0;
  double correction_m_total = 0.0;  ///< sum of applied position corrections, m
  double loop_correction_m_max = 0.0;
  uint64_t refused_total() const;
};

/// The correction pipeline of one robot. Not thread-safe.
class MapCorrection {
 public:
  /// fusion (not owned) must outlive this; on_jump(before, after) is called after every jump of
  /// the fused pose.
  MapCorrection(const SlamConfig& cfg, fusion::OdometryFusion& fusion,
                std::function<void(const Pose2&, const Pose2&)> on_jump);

  bool enabled() const { return cfg_.enabled; }
  /// One batch of n readings taken at t_s (firmware clock, s) from robot (fused pose, map frame).
  /// When it completes a pseudo-scan, the scan is matched and integrated into map. Returns the
  /// number of readings with a mount.
  size_t on_batch(double t_s, const Pose2& robot, const std::vector<mapping::SonarMount>& mounts,
                  const mapping::RangeReading* readings, size_t n, mapping::GlobalMap& map);
  /// Integrates the readings gathered so far (a run's end), as a keyframe.
  void flush(mapping::GlobalMap& map);

  const SlamCounters& counters() const { return counters_; }
  const KeyframeMap& keyframes() const { return keyframes_; }
  const PoseGraph& graph() const { return graph_; }
  /// The last match's result (status TooFewReadings before the first).
  const MatchResult& last_match() const { return last_match_; }
  /// Counters, timings and sizes as JSON (report.json's "slam" object, the live view's table).
  nlohmann::ordered_json report_json() const;

 private:
  void close_window(mapping::GlobalMap& map);
  MatchResult try_match(const PseudoScan& scan, const mapping::GlobalMap& map);
  bool apply_match(const PseudoScan& scan, const MatchResult& m, Pose2& keyframe_pose);
  void add_match_edge(uint32_t id, const MatchResult& m, const Pose2& prior,
                      mapping::GlobalMap& map);
  void close_loop(uint32_t id, mapping::GlobalMap& map);
  Eigen::Matrix3d odometry_cov(const PseudoScan& scan, const Pose2& rel) const;
  void jumped(const Pose2& before, const Pose2& after);

  SlamConfig cfg_;
  fusion::OdometryFusion& fusion_;
  std::function<void(const Pose2&, const Pose2&)> on_jump_;
  ScanWindow window_;
  ScanMatcher matcher_;
  DistanceField field_;
  KeyframeMap keyframes_;
  PoseGraph graph_;
  SlamCounters counters_;
  MatchResult last_match_;
  bool have_prev_ = false;
  Pose2 prev_anchor_;  ///< previous keyframe's pose, moved with every later jump (fused frame)
  uint32_t last_optimised_ = 0;
  std::unique_ptr<mapping::GlobalMap> match_map_;  ///< readings at keyframe poses, lagged
};

}  // namespace hm::slam
