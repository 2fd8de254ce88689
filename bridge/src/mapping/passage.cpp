/// @file
/// Staging waypoints in front of narrow passages (see passage.hpp).
#include "hm/bridge/mapping/passage.hpp"

#include <algorithm>
#include <cmath>

#include "hm/bridge/mapping/planner_field.hpp"

namespace hm::mapping {

namespace {

constexpr uint8_t kOcc = static_cast<uint8_t>(CellClass::Occupied);

// Nearest Occupied cell to b within radius_cells; with side set, only those on the other side of
// b from side (negative dot product). False when there is none.
bool nearest_obstacle(const ClassGridView& g, Cell b, int32_t radius_cells, const Cell* side,
                      Cell& out) {
  double best = 1e18;
  for (int32_t dy = -radius_cells; dy <= radius_cells; ++dy) {
    for (int32_t dx = -radius_cells; dx <= radius_cells; ++dx) {
      const Cell c{b.x + dx, b.y + dy};
      if (!g.contains(c) || g.cells[size_t(g.index_of(c))] != kOcc) continue;
      if (side != nullptr &&
          int64_t(dx) * (side->x - b.x) + int64_t(dy) * (side->y - b.y) >= 0) {
        continue;
      }
      const double d2 = double(dx) * dx + double(dy) * dy;
      if (d2 < best) {
        best = d2;
        out = c;
      }
    }
  }
  return best < 1e18;
}

}  // namespace

PassageStage find_passage_stage(const ClassGridView& obstacles,
                                const std::vector<uint8_t>& clearance, const PlannerGrid& grid,
                                const std::vector<Cell>& path, const PassageParams& p) {
  PassageStage out;
  const double half_units = 0.5 * p.narrow_width_cells * kStepCost;
  auto clear_units = [&](const Cell& c) -> double {
    return obstacles.contains(c) ? double(clearance[size_t(obstacles.index_of(c))]) : 255.0;
  };
  size_t i = 0;
  while (i < path.size() && clear_units(path[i]) < half_units) ++i;  // the start's own passage
  while (i < path.size()) {
    while (i < path.size() && clear_units(path[i]) >= half_units) ++i;
    if (i >= path.size()) break;
    size_t b = i;
    for (; i < path.size() && clear_units(path[i]) < half_units; ++i) {
      if (clear_units(path[i]) < clear_units(path[b])) b = i;
    }
    const Cell nb = path[b];
    const double clr_cells = clear_units(nb) / kStepCost;
    const int32_t r = static_cast<int32_t>(std::ceil(p.narrow_width_cells - clr_cells)) + 1;
    Cell j1;
    Cell j2;
    if (!nearest_obstacle(obstacles, nb, r, nullptr, j1) ||
        !nearest_obstacle(obstacles, nb, r, &j1, j2) ||
        std::hypot(double(j2.x - j1.x), double(j2.y - j1.y)) >= p.narrow_width_cells) {
      continue;  // an obstacle on one side only: along a wall, not through a passage
    }
    // Axis: perpendicular to the jambs, pointing the way the path goes through.
    const double jx = double(j2.x - j1.x);
    const double jy = double(j2.y - j1.y);
    const double jn = std::hypot(jx, jy);
    double ax = -jy / jn;
    double ay = jx / jn;
    const Cell from = path[b >= 3 ? b - 3 : 0];
    const Cell to = path[std::min(path.size() - 1, b + 3)];
    if (ax * (to.x - from.x) + ay * (to.y - from.y) < 0.0) {
      ax = -ax;
      ay = -ay;
    }
    const Cell start = path.front();
    const double rx = double(start.x - nb.x);
    const double ry = double(start.y - nb.y);
    const double along = rx * ax + ry * ay;  // negative: before the passage
    const double lateral = std::abs(rx * ay - ry * ax);
    if (along <= 0.0 && along >= -p.stage_cells - p.aligned_cells && lateral <= p.aligned_cells) {
      return out;  // already lined up
    }
    const Cell stage{static_cast<int32_t>(std::lround(nb.x - ax * p.stage_cells)),
                     static_cast<int32_t>(std::lround(nb.y - ay * p.stage_cells))};
    if (!grid.free(stage) || !line_of_sight(grid, stage, nb) || !line_of_sight(grid, start, stage)) {
      return out;
    }
    out.valid = true;
    out.narrow_index = b;
    out.stage = stage;
    return out;
  }
  return out;
}

}  // namespace hm::mapping
