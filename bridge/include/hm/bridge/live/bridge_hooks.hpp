/// @file
/// The one call the loops that own a BridgeCore make to feed the live view. Header-only on
/// purpose: hm_live does not depend on hm_link; the programs that have a BridgeCore (handymap-bridge,
/// handymap-sim) link both.
#pragma once
#include <vector>

#include "hm/bridge/link/bridge_core.hpp"
#include "hm/bridge/live/live_session.hpp"
#include "hm/bridge/mapping/explorer.hpp"

namespace hm::live {

/// Publishes core's state to live when live.view.publish_due() (at most
/// LiveViewConfig::publish_rate_hz times per wall-clock second) or when force is set (use it once
/// after the run): the map (both layers), the fused trajectory points recorded since the last call,
/// the fused pose and, in simulation, truth (map frame; null = none), the frontier explorer's
/// frontiers, the planned path (the waypoints sent to the firmware), and BridgeCore::report_json() as the statistics table. Must be called from the
/// thread that owns core (BridgeCore is not thread-safe); costs one clock read when not due.
inline void publish_bridge(LiveSession& live, const link::BridgeCore& core,
                           const mapping::Pose2* truth = nullptr, bool force = false) {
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
  live.view.publish_stats(core.report_json());
}

}  // namespace hm::live
