/// @file
/// Coverage probe (see coverage_probe.hpp).
#include "hm/bridge/mapping/coverage_probe.hpp"

#include <algorithm>
#include <cmath>

namespace hm::mapping {

CoverageProbe::CoverageProbe(const TruthGrid& truth, double est_res_m, Point2 start) {
  const int32_t w = truth.width;
  const int32_t h = truth.height;
  const double tres = truth.resolution_m;
  const uint8_t kFree = static_cast<uint8_t>(CellClass::Free);
  auto idx = [w](int32_t x, int32_t y) { return size_t(int64_t(y) * w + x); };
  const int32_t sx = static_cast<int32_t>(std::floor((start.x_m - truth.origin_x_m) / tres));
  const int32_t sy = static_cast<int32_t>(std::floor((start.y_m - truth.origin_y_m) / tres));
  if (sx < 0 || sy < 0 || sx >= w || sy >= h || truth.cells[idx(sx, sy)] != kFree) {
    return;
  }
  // Observable Free cells: 4-connected to the start through Free cells (as score_map).
  std::vector<uint8_t> seen(truth.cells.size(), 0);
  std::vector<int64_t> stack{int64_t(idx(sx, sy))};
  seen[idx(sx, sy)] = 1;
  std::vector<Cell> est;
  while (!stack.empty()) {
    const int64_t i = stack.back();
    stack.pop_back();
    const int32_t x = int32_t(i % w);
    const int32_t y = int32_t(i / w);
    est.push_back(
        Cell{static_cast<int32_t>(std::floor((truth.origin_x_m + (x + 0.5) * tres) / est_res_m)),
             static_cast<int32_t>(std::floor((truth.origin_y_m + (y + 0.5) * tres) / est_res_m))});
    const int32_t n4[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (const auto& d : n4) {
      const int32_t nx = x + d[0];
      const int32_t ny = y + d[1];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h || seen[idx(nx, ny)] != 0 ||
          truth.cells[idx(nx, ny)] != kFree) {
        continue;
      }
      seen[idx(nx, ny)] = 1;
      stack.push_back(int64_t(idx(nx, ny)));
    }
  }
  total_ = int64_t(est.size());
  std::sort(est.begin(), est.end());
  for (const Cell& c : est) {
    if (!cells_.empty() && cells_.back().first == c) {
      ++cells_.back().second;
    } else {
      cells_.emplace_back(c, 1u);
    }
  }
}

double CoverageProbe::coverage(const GlobalMap& map) const {
  if (total_ == 0) {
    return 0.0;
  }
  int64_t known = 0;
  for (const auto& c : cells_) {
    known += map.cell_class(c.first) != CellClass::Unknown ? c.second : 0;
  }
  return double(known) / double(total_);
}

}  // namespace hm::mapping
