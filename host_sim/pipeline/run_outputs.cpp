// The pieces of a run's output (see run_outputs.hpp).
#include "hm/sim/run_outputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <system_error>

namespace hm::sim {

mapping::TruthGrid truth_in_map_frame(const World& world, const Pose2& start) {
  const double res = world.resolution_m();
  const MapFrame frame{start};
  // The world's corners in the map frame give the grid's extent.
  double lo_x = 1e300, lo_y = 1e300, hi_x = -1e300, hi_y = -1e300;
  for (int k = 0; k < 4; ++k) {
    double wx = 0.0, wy = 0.0;
    world.map_to_world((k & 1) ? world.width_cells() * res : 0.0,
                       (k & 2) ? world.height_cells() * res : 0.0, wx, wy);
    const Pose2 m = frame.to_map(Pose2{wx, wy, 0.0});
    const double mx = m.x_m, my = m.y_m;
    lo_x = std::min(lo_x, mx);
    lo_y = std::min(lo_y, my);
    hi_x = std::max(hi_x, mx);
    hi_y = std::max(hi_y, my);
  }
  mapping::TruthGrid t;
  t.resolution_m = res;
  // The grid starts at the world's own corner so that, for start headings that are multiples of
  // 90 degrees, every truth cell is exactly one world cell (no resampling blur).
  t.origin_x_m = lo_x;
  t.origin_y_m = lo_y;
  t.width = std::max<int32_t>(1, static_cast<int32_t>(std::lround((hi_x - lo_x) / res)));
  t.height = std::max<int32_t>(1, static_cast<int32_t>(std::lround((hi_y - lo_y) / res)));
  t.cells.assign(static_cast<size_t>(t.width) * static_cast<size_t>(t.height),
                 static_cast<uint8_t>(mapping::CellClass::Unknown));
  const int16_t free_max = static_cast<int16_t>(std::floor(100.0 * world.free_thresh()));
  for (int32_t j = 0; j < t.height; ++j) {
    for (int32_t i = 0; i < t.width; ++i) {
      const double mx = t.origin_x_m + (i + 0.5) * res, my = t.origin_y_m + (j + 0.5) * res;
      const Pose2 w = frame.to_world(Pose2{mx, my, 0.0});
      const double wx = w.x_m, wy = w.y_m;
      int ix = 0, iy = 0;
      if (!world.cell_of(wx, wy, ix, iy)) continue;
      mapping::CellClass k = mapping::CellClass::Unknown;
      const int16_t v = world.cell(ix, iy);
      if (world.is_solid(ix, iy)) {
        k = mapping::CellClass::Occupied;
      } else if (v >= 0 && v <= free_max) {
        k = mapping::CellClass::Free;
      }
      t.cells[static_cast<size_t>(j) * static_cast<size_t>(t.width) + static_cast<size_t>(i)] =
          static_cast<uint8_t>(k);
    }
  }
  return t;
}

std::string ascii_preview(const mapping::GlobalMap& map, mapping::Point2 robot, int max_cols) {
  mapping::Cell lo, hi;
  const mapping::Cell rc = map.cell_of(robot.x_m, robot.y_m);
  if (!map.observed_bounds(lo, hi)) lo = hi = rc;
  lo.x = std::min(lo.x, rc.x);
  lo.y = std::min(lo.y, rc.y);
  hi.x = std::max(hi.x, rc.x);
  hi.y = std::max(hi.y, rc.y);
  const int32_t w = hi.x - lo.x + 1;
  const int32_t k = std::max<int32_t>(1, (w + max_cols - 1) / std::max(1, max_cols));
  const int32_t ky = 2 * k;  // terminal characters are about twice as tall as wide
  std::string s;
  for (int32_t top = hi.y; top >= lo.y; top -= ky) {
    for (int32_t left = lo.x; left <= hi.x; left += k) {
      bool occ = false, fr = false, rob = false;
      for (int32_t y = top; y > top - ky && y >= lo.y; --y) {
        for (int32_t x = left; x < left + k && x <= hi.x; ++x) {
          const mapping::CellClass c = map.cell_class(mapping::Cell{x, y});
          occ = occ || c == mapping::CellClass::Occupied;
          fr = fr || c == mapping::CellClass::Free;
          rob = rob || (x == rc.x && y == rc.y);
        }
      }
      s += rob ? 'R' : occ ? '#' : fr ? '.' : ' ';
    }
    s += '\n';
  }
  return s;
}

std::string write_trajectory_csv(const std::vector<TrajectorySample>& samples,
                                 const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return path + ": cannot open for writing";
  std::fputs(
      "# true_* = ground truth in the map frame (the firmware's start frame), est_* = the bridge's "
      "fused estimate, fw_* = the firmware's odometry, world_* = ground truth in the world frame\n",
      f);
  std::fputs(
      "t_s,true_x_m,true_y_m,true_theta_rad,est_x_m,est_y_m,est_theta_rad,fw_x_m,fw_y_m,fw_theta_"
      "rad,"
      "world_x_m,world_y_m,world_theta_rad\n",
      f);
  for (const TrajectorySample& t : samples) {
    std::fprintf(f, "%.3f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n", t.t_s,
                 t.true_map.x_m, t.true_map.y_m, t.true_map.theta_rad, t.estimate.x_m,
                 t.estimate.y_m, t.estimate.theta_rad, t.firmware.x_m, t.firmware.y_m,
                 t.firmware.theta_rad, t.true_world.x_m, t.true_world.y_m, t.true_world.theta_rad);
  }
  const bool ok = std::fflush(f) == 0 && std::ferror(f) == 0;
  std::fclose(f);
  return ok ? "" : path + ": write failed";
}

std::string report_url(const std::string& dir) {
  std::error_code ec;
  std::filesystem::path p =
      std::filesystem::absolute(std::filesystem::path(dir) / "report.html", ec);
  if (ec) p = std::filesystem::path(dir) / "report.html";
  return "file://" + p.lexically_normal().string();
}

}  // namespace hm::sim
