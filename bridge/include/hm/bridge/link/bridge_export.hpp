/// @file
/// A bridge run's files: the map (map_server PGM + YAML, PNG with the fused trajectory in red, the
/// firmware's odometry in orange and the caller's extra trajectories, counts PGM, cells CSV) and
/// report.json (BridgeCore::report_json() merged with the caller's keys, which win).
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hm/bridge/link/bridge_core.hpp"
#include "hm/bridge/mapping/export.hpp"

namespace hm::link {

/// Writes core's map and report into dir (created). Returns the first failure.
mapping::IoResult export_bridge(
    const BridgeCore& core, const std::string& dir,
    const std::vector<mapping::Trajectory>& extra_trajectories = {},
    const nlohmann::ordered_json& extra_report = nlohmann::ordered_json::object());

}  // namespace hm::link
