// A GlobalMap painted cell by cell for the explorer tests: every cell whose centre lies in
// [x0, x1) x [y0, y1) (m, default 0.05 m cells) takes the class f gives for its centre, as
// log-odds -3 (Free) or +3 (Occupied); Unknown leaves it untouched.
#pragma once
#include <cmath>
#include <cstdint>
#include <functional>

#include "hm/bridge/mapping/global_map.hpp"

namespace hm::mapping::test {

using CellPainter = std::function<CellClass(double x_m, double y_m)>;

inline GlobalMap painted_map(double x0, double y0, double x1, double y1, const CellPainter& f) {
  GlobalMap map;
  const double res = map.resolution_m();
  for (int32_t y = int32_t(std::floor(y0 / res)); y < int32_t(std::ceil(y1 / res)); ++y) {
    for (int32_t x = int32_t(std::floor(x0 / res)); x < int32_t(std::ceil(x1 / res)); ++x) {
      const CellClass k = f((x + 0.5) * res, (y + 0.5) * res);
      if (k != CellClass::Unknown) map.add_logodds(Cell{x, y}, k == CellClass::Free ? -3.0 : 3.0);
    }
  }
  return map;
}

}  // namespace hm::mapping::test
