// The pieces of a run's output: the ground truth in the map frame (for the map scores), the ASCII
// map preview, trajectory.csv and the report's file:// link.
#pragma once

#include <string>
#include <vector>

#include "hm/bridge/mapping/accuracy.hpp"
#include "hm/bridge/mapping/global_map.hpp"
#include "hm/sim/firmware_target.hpp"
#include "hm/sim/world.hpp"

namespace hm::sim {

/// Ground truth of @p world as seen from the firmware's map frame (origin at @p start, x along its
/// heading), at the world's resolution: Occupied where the world is solid, Free where its value is
/// in [0, 100 * free_thresh], Unknown elsewhere (and outside the map).
mapping::TruthGrid truth_in_map_frame(const World& world, const Pose2& start);

/// ASCII preview of the class layer over its observed bounds, at most @p max_cols columns (each
/// character covers k x 2k cells: '#' any occupied, '.' any free, ' ' unknown), with 'R' at
/// @p robot (map frame). Lines end with '\n'; top line = largest y.
std::string ascii_preview(const mapping::GlobalMap& map, mapping::Point2 robot, int max_cols = 100);

/// Writes trajectory.csv (header line, then one line per sample). Returns "" or an error naming
/// the file.
std::string write_trajectory_csv(const std::vector<TrajectorySample>& samples,
                                 const std::string& path);

/// "file:///absolute/dir/report.html" for the summary line.
std::string report_url(const std::string& dir);

}  // namespace hm::sim
