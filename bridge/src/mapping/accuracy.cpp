/// @file
/// Accuracy scoring against ground truth (definitions in accuracy.hpp).
#include "hm/bridge/mapping/accuracy.hpp"

#include <algorithm>
#include <cmath>

namespace hm::mapping {

namespace {

constexpr uint8_t kFree = static_cast<uint8_t>(CellClass::Free);
constexpr uint8_t kOcc = static_cast<uint8_t>(CellClass::Occupied);

double ratio(int64_t a, int64_t b) {
  return b == 0 ? 0.0 : double(a) / double(b);
}

}  // namespace

AccuracyResult score_map(const ClassGridView& est, double est_res_m, const TruthGrid& truth,
                         Point2 start) {
  AccuracyResult out;
  const int32_t w = truth.width;
  const int32_t h = truth.height;
  const double tres = truth.resolution_m;
  auto tidx = [w](int32_t x, int32_t y) { return size_t(int64_t(y) * w + x); };
  const int32_t sx = static_cast<int32_t>(std::floor((start.x_m - truth.origin_x_m) / tres));
  const int32_t sy = static_cast<int32_t>(std::floor((start.y_m - truth.origin_y_m) / tres));
  if (sx < 0 || sy < 0 || sx >= w || sy >= h || truth.cells[tidx(sx, sy)] != kFree) {
    return out;
  }
  // Observable: flood fill over Free (4-connected), then Occupied 8-neighbours.
  std::vector<uint8_t> obs(truth.cells.size(), 0);  // 1 free, 2 occupied
  std::vector<int64_t> stack{int64_t(tidx(sx, sy))};
  obs[tidx(sx, sy)] = 1;
  while (!stack.empty()) {
    const int64_t i = stack.back();
    stack.pop_back();
    const int32_t x = int32_t(i % w);
    const int32_t y = int32_t(i / w);
    for (int32_t dy = -1; dy <= 1; ++dy) {
      for (int32_t dx = -1; dx <= 1; ++dx) {
        const int32_t nx = x + dx;
        const int32_t ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= w || ny >= h || obs[tidx(nx, ny)] != 0) {
          continue;
        }
        const uint8_t t = truth.cells[tidx(nx, ny)];
        if (t == kOcc) {
          obs[tidx(nx, ny)] = 2;
        } else if (t == kFree && (dx == 0 || dy == 0)) {
          obs[tidx(nx, ny)] = 1;
          stack.push_back(int64_t(tidx(nx, ny)));
        }
      }
    }
  }
  auto est_cell_of = [&](double x_m, double y_m) {
    return Cell{static_cast<int32_t>(std::floor(x_m / est_res_m)),
                static_cast<int32_t>(std::floor(y_m / est_res_m))};
  };
  int64_t covered = 0;
  int64_t known = 0;
  int64_t matched = 0;
  int64_t recalled = 0;
  int64_t as_free = 0;
  for (int32_t y = 0; y < h; ++y) {
    for (int32_t x = 0; x < w; ++x) {
      const uint8_t o = obs[tidx(x, y)];
      if (o == 0) {
        continue;
      }
      const Cell e =
          est_cell_of(truth.origin_x_m + (x + 0.5) * tres, truth.origin_y_m + (y + 0.5) * tres);
      const CellClass k = est.at(e);
      const bool truth_free = o == 1;
      if (truth_free) {
        ++out.observable_free;
      } else {
        ++out.observable_occupied;
      }
      if (k != CellClass::Unknown) {
        ++known;
        covered += truth_free ? 1 : 0;
        matched += (k == (truth_free ? CellClass::Free : CellClass::Occupied)) ? 1 : 0;
      }
      if (!truth_free) {
        as_free += k == CellClass::Free ? 1 : 0;
        bool near = false;
        for (int32_t dy = -1; dy <= 1 && !near; ++dy) {
          for (int32_t dx = -1; dx <= 1 && !near; ++dx) {
            near = est.at(Cell{e.x + dx, e.y + dy}) == CellClass::Occupied;
          }
        }
        recalled += near ? 1 : 0;
      }
    }
  }
  // Precision over estimated Occupied cells: any truth-Occupied centre in the 3 x 3 block.
  int64_t precise = 0;
  for (int32_t ly = 0; ly < est.height; ++ly) {
    for (int32_t lx = 0; lx < est.width; ++lx) {
      if (est.cells[size_t(int64_t(ly) * est.width + lx)] != kOcc) {
        continue;
      }
      ++out.estimated_occupied;
      const int32_t ex = est.origin_x + lx;
      const int32_t ey = est.origin_y + ly;
      // Truth cells with centre in [(ex-1)*r, (ex+2)*r): i with origin + (i+0.5)*tres in range.
      const int32_t x0 = std::max(
          0,
          static_cast<int32_t>(std::ceil(((ex - 1) * est_res_m - truth.origin_x_m) / tres - 0.5)));
      const int32_t x1 = std::min(
          w,
          static_cast<int32_t>(std::ceil(((ex + 2) * est_res_m - truth.origin_x_m) / tres - 0.5)));
      const int32_t y0 = std::max(
          0,
          static_cast<int32_t>(std::ceil(((ey - 1) * est_res_m - truth.origin_y_m) / tres - 0.5)));
      const int32_t y1 = std::min(
          h,
          static_cast<int32_t>(std::ceil(((ey + 2) * est_res_m - truth.origin_y_m) / tres - 0.5)));
      bool hit = false;
      for (int32_t y = y0; y < y1 && !hit; ++y) {
        for (int32_t x = x0; x < x1 && !hit; ++x) {
          hit = truth.cells[tidx(x, y)] == kOcc;
        }
      }
      precise += hit ? 1 : 0;
    }
  }
  out.coverage = ratio(covered, out.observable_free);
  out.accuracy = ratio(matched, known);
  out.occupied_recall = ratio(recalled, out.observable_occupied);
  out.occupied_precision = ratio(precise, out.estimated_occupied);
  out.walls_as_free = ratio(as_free, out.observable_occupied);
  return out;
}

AccuracyResult score_map(const GlobalMap& map, const TruthGrid& truth, Point2 start) {
  return score_map(map.class_view(), map.resolution_m(), truth, start);
}

AccuracyResult score_counts(const GlobalMap& map, const TruthGrid& truth, Point2 start) {
  std::vector<uint8_t> classes;
  return score_map(map.counts_class_view(classes), map.resolution_m(), truth, start);
}

}  // namespace hm::mapping
