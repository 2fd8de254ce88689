/// @file
/// The run's files from a BridgeCore (bridge_export.hpp).
#include "hm/bridge/link/bridge_export.hpp"

#include <filesystem>
#include <system_error>

namespace hm::link {

mapping::IoResult export_bridge(const BridgeCore& core, const std::string& dir,
                                const std::vector<mapping::Trajectory>& extra_trajectories,
                                const nlohmann::ordered_json& extra_report) {
  std::vector<mapping::Point2> fused;
  std::vector<mapping::Point2> fw;
  for (const TrajectoryPoint& t : core.trajectory()) {
    fused.push_back(mapping::Point2{t.fused.x_m, t.fused.y_m});
    fw.push_back(mapping::Point2{t.firmware.x_m, t.firmware.y_m});
  }
  std::vector<mapping::Trajectory> trajs = extra_trajectories;
  mapping::Trajectory odo;
  odo.points = fw;
  odo.r = 255;
  odo.g = 140;
  odo.b = 0;
  trajs.push_back(odo);
  trajs.push_back(mapping::estimated_trajectory(fused));
  const auto* fe = dynamic_cast<const mapping::FrontierExplorer*>(core.explorer());
  nlohmann::ordered_json report = core.report_json();
  if (extra_report.is_object()) {
    for (auto it = extra_report.begin(); it != extra_report.end(); ++it)
      report[it.key()] = it.value();
  }
  mapping::IoResult r = mapping::export_run(core.map(), dir, trajs,
                                            fe != nullptr ? &fe->frontiers() : nullptr, report);
  // The board's window alone, when one came in (a board built without the grid sends none: then
  // no window image from an earlier run is left in the folder either).
  if (r.ok && core.window().valid()) {
    r = write_window_images(core.window(), core.hello().count_max, dir + "/window.pgm",
                            dir + "/window.png");
  } else if (r.ok) {
    std::error_code ec;
    std::filesystem::remove(dir + "/window.pgm", ec);
    std::filesystem::remove(dir + "/window.png", ec);
  }
  return r;
}

mapping::IoResult BridgeCore::export_to(const std::string& dir,
                                        const std::vector<mapping::Trajectory>& extra_trajectories,
                                        const nlohmann::ordered_json& extra_report) const {
  return export_bridge(*this, dir, extra_trajectories, extra_report);
}

}  // namespace hm::link
