/// @file
/// The one call the loops that own a BridgeCore make to feed the live view. Header-only on
/// purpose: hm_live does not depend on hm_link; the programs that have a BridgeCore
/// (handymap-bridge, handymap-sim) link both.
#pragma once
#include <vector>

#include <nlohmann/json.hpp>

#include "hm/bridge/link/bridge_core.hpp"
#include "hm/bridge/live/live_session.hpp"
#include "hm/bridge/mapping/explorer.hpp"

namespace hm::live {

/// Publishes core's state to live when live.view.publish_due() (at most
/// LiveViewConfig::publish_rate_hz times per wall-clock second) or when force is set (use it once
/// after the run): the map (both layers), the fused trajectory points recorded since the last call,
/// the fused pose and, in simulation, truth (map frame; null = none), the frontier explorer's
/// frontiers, the planned path (the waypoints sent to the firmware), BridgeCore::report_json()
/// with figures' keys merged in (the simulator's coverage, accuracy, estimate_error_m, ...) as the
/// statistics table, and a time-series sample at t_s (< 0 = wall clock; see
/// LiveView::publish_sample()): link_errors (CRC errors + frames lost + resyncs) and, when figures
/// has them, coverage, accuracy and pose_error_m (= estimate_error_m). Must be called from the
/// thread that owns core (BridgeCore is not thread-safe); costs one clock read when not due.
inline void publish_bridge(LiveSession& live, const link::BridgeCore& core,
                           const mapping::Pose2* truth = nullptr, bool force = false,
                           const nlohmann::ordered_json& figures = nlohmann::ordered_json::object(),
                           double t_s = -1.0) {
  if (!force && !live.view.publish_due()) {
    return;
  }
  live.view.publish_map(core.map());
  const std::vector<link::TrajectoryPoint>& traj = core.trajectory();
  if (live.trajectory_cursor > traj.size()) {
    live.trajectory_cursor = 0;
  }
  std::vector<mapping::Point2> points;
  points.reserve(traj.size() - live.trajectory_cursor);
  for (std::size_t i = live.trajectory_cursor; i < traj.size(); ++i) {
    points.push_back({traj[i].fused.x_m, traj[i].fused.y_m});
  }
  live.trajectory_cursor = traj.size();
  live.view.publish_trajectory_points(points);
  live.view.publish_pose(core.fused_pose(), truth);
  if (const auto* fe = dynamic_cast<const mapping::FrontierExplorer*>(core.explorer())) {
    live.view.publish_frontiers(fe->frontiers());
  }
  live.view.publish_path(core.planned_path());
  nlohmann::ordered_json report = core.report_json();
  for (auto it = figures.begin(); it != figures.end(); ++it) {
    report[it.key()] = it.value();
  }
  live.view.publish_stats(report);
  const link::LinkStats& st = core.stats();
  nlohmann::ordered_json sample = {{"link_errors", st.crc_errors + st.frames_lost + st.resyncs}};
  for (const char* key : {"coverage", "accuracy"}) {
    if (figures.contains(key)) sample[key] = figures[key];
  }
  if (figures.contains("estimate_error_m")) sample["pose_error_m"] = figures["estimate_error_m"];
  live.view.publish_sample(t_s, sample);
}

}  // namespace hm::live
