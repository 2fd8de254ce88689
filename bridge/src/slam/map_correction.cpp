/// @file
/// MapCorrection: pseudo-scans, matches into the filter, keyframes, loop closures
/// (map_correction.hpp; rationale at the end).
#include "hm/bridge/slam/map_correction.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <utility>

namespace hm::slam {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void add_time(double ms, double& total, double& max) {
  total += ms;
  max = std::max(max, ms);
}

/// cov (x, y, theta in the map frame) expressed in the frame of a pose with heading theta_rad.
Eigen::Matrix3d rotated_into(const Eigen::Matrix3d& cov, double theta_rad) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  const double c = std::cos(theta_rad), s = std::sin(theta_rad);
  r(0, 0) = c;
  r(0, 1) = s;
  r(1, 0) = -s;
  r(1, 1) = c;
  return r * cov * r.transpose();
}

}  // namespace

uint64_t SlamCounters::refused_total() const {
  uint64_t n = refused_filter_gate;
  for (size_t i = 1; i < refused.size(); ++i) n += refused[i];
  return n;
}

MapCorrection::MapCorrection(const SlamConfig& cfg, fusion::OdometryFusion& fusion,
                             std::function<void(const Pose2&, const Pose2&)> on_jump)
    : cfg_(cfg),
      fusion_(fusion),
      on_jump_(std::move(on_jump)),
      window_(cfg.window),
      matcher_(cfg.match) {}

size_t MapCorrection::on_batch(double t_s, const Pose2& robot,
                               const std::vector<mapping::SonarMount>& mounts,
                               const mapping::RangeReading* readings, size_t n,
                               mapping::GlobalMap& map) {
  window_.add(t_s, robot, mounts, readings, n);
  if (window_.full()) close_window(map);
  return size_t(std::count_if(readings, readings + n, [&](const mapping::RangeReading& r) {
    return r.sensor_index < mounts.size();
  }));
}

void MapCorrection::flush(mapping::GlobalMap& map) {
  if (!window_.empty()) close_window(map);
}

void MapCorrection::jumped(const Pose2& before, const Pose2& after) {
  window_.on_fused_pose_jumped(before, after);
  prev_anchor_ = moved_with(before, after, prev_anchor_);
  if (on_jump_) on_jump_(before, after);
}

Eigen::Matrix3d MapCorrection::odometry_cov(const PseudoScan& scan, const Pose2& rel) const {
  const double d = std::max(scan.path_m, std::hypot(rel.x_m, rel.y_m));
  const double var_th =
      cfg_.odom_var_theta_floor_rad2 + cfg_.odom_var_theta_per_m * d +
      cfg_.odom_var_theta_per_rad * std::max(scan.turn_rad, std::fabs(rel.theta_rad)) +
      cfg_.odom_var_theta_per_s * scan.duration_s;
  const double var_along = cfg_.odom_var_xy_floor_m2 + cfg_.odom_var_xy_per_m * d;
  const double var_across = var_along + d * d * var_th / 3.0;
  const double a = std::atan2(rel.y_m, rel.x_m);
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  cov(0, 0) = var_along * c * c + var_across * s * s;
  cov(1, 1) = var_along * s * s + var_across * c * c;
  cov(0, 1) = cov(1, 0) = (var_along - var_across) * c * s;
  cov(2, 2) = var_th;
  return cov;
}

MatchResult MapCorrection::try_match(const PseudoScan& scan, const mapping::GlobalMap& map) {
  MatchResult m;
  m.pose = scan.anchor;
  const std::vector<ArcReading> arcs = arc_readings(scan, cfg_.match);
  m.readings = arcs.size();
  if (arcs.size() < cfg_.match.min_readings) return m;
  const auto t0 = std::chrono::steady_clock::now();
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
  MatchConfig mc = cfg_.match;
  // Search half-widths from the filter's uncertainty.
  const fusion::Ekf::Mat& p = fusion_.ekf().covariance();
  const Eigen::Matrix2d pxy = p.topLeftCorner<2, 2>();
  const double sig_xy = std::sqrt(
      std::max(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(pxy).eigenvalues()(1), 0.0));
  const double sig_th = std::sqrt(std::max(p(2, 2), 0.0));
  const double w_xy = std::clamp(3.0 * sig_xy, cfg_.search_xy_min_m, cfg_.search_xy_max_m);
  const double w_th =
      std::clamp(3.0 * sig_th, cfg_.search_theta_min_rad, cfg_.search_theta_max_rad);
  mc.search_xy_m = w_xy;
  match_bounds(arcs, scan.anchor, mc, x0, y0, x1, y1);
  const double seed_logodds =
      std::max(map.occupied_logodds(), std::log(cfg_.field_min_prob / (1.0 - cfg_.field_min_prob)));
  const size_t occupied =
      field_.build(map, x0, y0, x1, y1, cfg_.field_subdiv, seed_logodds, cfg_.field_max_dist_m);
  if (occupied < cfg_.match.min_occupied_cells) {
    m.status = MatchStatus::EmptyMap;
    return m;
  }
  m = matcher_.match(field_, arcs, scan.anchor, w_xy, w_th);
  add_time(ms_since(t0), counters_.match_ms_total, counters_.match_ms_max);
  ++counters_.matches_tried;
  return m;
}

bool MapCorrection::apply_match(const PseudoScan& scan, const MatchResult& m,
                                Pose2& keyframe_pose) {
  // The match corrects the anchor; the filter's state is a little later: carry the correction
  // over the fused motion since the anchor (the covariance through the same lever arm).
  const Pose2 before = fusion_.pose();
  const Pose2 rel = geo::relative(scan.anchor, before);
  const Pose2 z = geo::compose(m.pose, rel);
  Eigen::Matrix3d j = Eigen::Matrix3d::Identity();
  j(0, 2) = -(z.y_m - m.pose.y_m);
  j(1, 2) = z.x_m - m.pose.x_m;
  const Eigen::Matrix3d cov = j * m.cov * j.transpose();
  const fusion::Outcome o = fusion_.on_pose_measurement(fusion_.ekf().time_s(), z, cov, true);
  if (o != fusion::Outcome::Applied) {
    ++counters_.refused_filter_gate;
    return false;
  }
  const Pose2 after = fusion_.pose();
  keyframe_pose = moved_with(before, after, scan.anchor);
  counters_.correction_m_total += geo::distance_m(before, after);
  jumped(before, after);
  return true;
}

void MapCorrection::close_window(mapping::GlobalMap& map) {
  // The matcher's layer, built like the exported map (created with the first stretch).
  if (!match_map_) match_map_ = std::make_unique<mapping::GlobalMap>(map.config());
  const PseudoScan scan = window_.take();
  ++counters_.pseudo_scans;
  const Pose2 odom_rel = have_prev_ ? geo::relative(prev_anchor_, scan.anchor) : Pose2{};
  Pose2 pose = scan.anchor;
  bool applied = false;
  last_match_ = MatchResult{};
  if (keyframes_.size() > 0) {
    last_match_ = try_match(scan, *match_map_);
    if (last_match_.status == MatchStatus::Ok) {
      applied = apply_match(scan, last_match_, pose);
    } else {
      ++counters_.refused[size_t(last_match_.status)];
    }
    if (applied) {
      ++counters_.matches_applied;
      if (last_match_.partial) ++counters_.matches_partial;
    }
  }
  const uint32_t id = keyframes_.add(scan, pose, *match_map_);
  graph_.add_node(pose);
  if (have_prev_) graph_.add_edge(id - 1, id, odom_rel, odometry_cov(scan, odom_rel), false);
  prev_anchor_ = pose;
  have_prev_ = true;
  if (applied) add_match_edge(id, last_match_, scan.anchor, map);
}

void MapCorrection::add_match_edge(uint32_t id, const MatchResult& m, const Pose2& prior,
                                   mapping::GlobalMap& map) {
  // The reference keyframe: the commonest owner of the matched cells (the current keyframe's own
  // cells were not in the map the scan matched).
  std::map<uint32_t, size_t> votes;
  for (const mapping::Cell& c : m.matched_cells) {
    const uint32_t o = keyframes_.owner(c);
    if (o != KeyframeMap::kNoOwner && o < id) ++votes[o];
  }
  uint32_t ref = KeyframeMap::kNoOwner;
  size_t best = 0;
  for (const auto& [k, n] : votes) {
    if (n > best) {
      best = n;
      ref = k;
    }
  }
  if (ref == KeyframeMap::kNoOwner || best < cfg_.loop_min_cells) return;
  const Keyframe& r = keyframes_.at(ref);
  const bool far = id - ref >= cfg_.loop_min_keyframes &&
                   keyframes_.at(id).path_m - r.path_m >= cfg_.loop_min_path_m;
  graph_.add_edge(ref, id, geo::relative(r.pose, m.pose), rotated_into(m.cov, r.pose.theta_rad),
                  far);
  const bool moved =
      geo::distance_m(m.pose, prior) >= cfg_.loop_trigger_m ||
      std::fabs(geo::wrap_rad(m.pose.theta_rad - prior.theta_rad)) >= cfg_.loop_trigger_rad;
  if (far && moved && cfg_.loop_closure && id - last_optimised_ >= cfg_.loop_min_gap_keyframes) {
    ++counters_.loop_closures;
    counters_.loop_correction_m_max =
        std::max(counters_.loop_correction_m_max, geo::distance_m(m.pose, prior));
    close_loop(id, map);
  }
}

void MapCorrection::close_loop(uint32_t id, mapping::GlobalMap& map) {
  const Pose2 newest_before = keyframes_.at(id).pose;
  const GraphSolveResult r = graph_.optimize(0, 30);
  ++counters_.optimisations;
  add_time(r.time_ms, counters_.optimise_ms_total, counters_.optimise_ms_max);
  last_optimised_ = id;
  if (!r.ok) return;
  for (uint32_t i = 0; i < keyframes_.size(); ++i) keyframes_.set_pose(i, graph_.pose(i));
  const auto t0 = std::chrono::steady_clock::now();
  keyframes_.render_all(*match_map_);
  keyframes_.render_readings(map);
  ++counters_.renders;
  add_time(ms_since(t0), counters_.render_ms_total, counters_.render_ms_max);
  // The current pose follows the newest keyframe.
  const Pose2 before = fusion_.pose();
  const Pose2 target = moved_with(newest_before, keyframes_.at(id).pose, before);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  cov.diagonal() << cfg_.loop_pose_var_m2, cfg_.loop_pose_var_m2, cfg_.loop_pose_var_rad2;
  if (fusion_.on_pose_measurement(fusion_.ekf().time_s(), target, cov, false) ==
      fusion::Outcome::Applied) {
    const Pose2 after = fusion_.pose();
    jumped(before, after);
  }
}

nlohmann::ordered_json MapCorrection::report_json() const {
  const SlamCounters& c = counters_;
  nlohmann::ordered_json refused = nlohmann::ordered_json::object();
  for (int i = 1; i < kMatchStatuses; ++i)
    refused[match_status_name(static_cast<MatchStatus>(i))] = c.refused[size_t(i)];
  refused["filter_gate"] = c.refused_filter_gate;
  auto mean = [](double total, uint64_t n) { return n > 0 ? total / double(n) : 0.0; };
  return nlohmann::ordered_json{{"enabled", cfg_.enabled},
                                {"pseudo_scans", c.pseudo_scans},
                                {"keyframes", keyframes_.size()},
                                {"matches_tried", c.matches_tried},
                                {"matches_applied", c.matches_applied},
                                {"matches_partial", c.matches_partial},
                                {"matches_refused", c.refused_total()},
                                {"refused", refused},
                                {"loop_closures", c.loop_closures},
                                {"graph_optimisations", c.optimisations},
                                {"graph_edges", graph_.edges().size()},
                                {"map_renders", c.renders},
                                {"match_ms_mean", mean(c.match_ms_total, c.matches_tried)},
                                {"match_ms_max", c.match_ms_max},
                                {"optimise_ms_mean", mean(c.optimise_ms_total, c.optimisations)},
                                {"optimise_ms_max", c.optimise_ms_max},
                                {"render_ms_mean", mean(c.render_ms_total, c.renders)},
                                {"render_ms_max", c.render_ms_max},
                                {"correction_m_total", c.correction_m_total},
                                {"loop_correction_m_max", c.loop_correction_m_max},
                                {"stored_readings", keyframes_.readings()},
                                {"stored_bytes", keyframes_.bytes()}};
}

}  // namespace hm::slam

// Rationale
// - Two layers. The matcher's layer holds a stretch's readings only once its pseudo-scan closed,
//   at the matched pose: the scan is matched against a layer that never held its own readings (a
//   scan always fits itself). The exported map and the explorer take every reading at once, at
//   its fused pose: a map lagging one stretch starves the explorer (with 3 m stretches it found
//   no frontier and stopped after 4 s). A loop closure re-renders both from the keyframes.
// - Stretch length: sonar arcs turned about their sensor still touch the same walls, so a
//   pseudo-scan's heading, and with it its position, rests on the lever arm of the stretch
//   driven. Over 0.5 m nearly every match came out degenerate in heading (long_lab seed 2: 708
//   of 784 refused as degenerate, 0 applied); over 3 m the wheels and gyro are still good to a
//   few millimetres and a tenth of a degree, and matches are applied (docs/slam.md).
// - Gain: a match that agrees with the prior is information too (it bounds the pose against the
//   map); refusing matches that gain little left only the ones that moved the pose far, most of
//   them wrong. The other tests (inliers, edge, degeneracy) and the filter's gate stay.
// - The filter has the last word on a match: it may still gate it against its own covariance;
//   a gated match leaves the keyframe at the fused pose.
// - Odometry edges use the fused relative motion with the jumps removed (prev_anchor_ moves with
//   every jump), which is the wheels-and-gyro motion between the two anchors. Their variances
//   grow with distance, turn and time (gyro bias drift).
// - Match edges join a keyframe to the commonest owner of the cells it matched: a scan matched in
//   a room mapped long ago constrains it against the keyframe that mapped the room. Only a match
//   against an owner far back along the path that also moved the pose noticeably closes a loop:
//   in a room revisited all the time the graph already agrees with the map and nothing is
//   re-rendered. Loop edges are robust (Huber), the others plain.
// - After the optimisation the newest keyframe's move is applied to the filter without its gate
//   (the graph is the better estimate), with a modest variance so the filter keeps some doubt.
