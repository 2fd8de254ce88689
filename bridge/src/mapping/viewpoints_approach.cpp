/// @file
/// Viewpoint search, the approach step: the nearest reachable place to a frontier without a useful
/// viewpoint, or a probe through a gap (see viewpoints.hpp and the notes of explorer.cpp).
#include <cmath>
#include <limits>

#include "hm/bridge/mapping/viewpoints.hpp"

namespace hm::mapping {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

ViewGoal ViewpointSearch::approach(const CostGrid& cost, const ViewMemory& mem, double res_m,
                                   int32_t keep, double hysteresis_cells,
                                   const std::function<bool(Cell, Cell)>& probe_ok) {
  field_.finish();
  const PlannerGrid& pg = cost.grid;
  ViewGoal goal;
  ViewGoal kept;
  uint32_t best_cost = kUnreached;
  uint32_t kept_cost = kUnreached;
  for (size_t si = 0; si < samples_.size(); ++si) {
    const Sample& s = samples_[si];
    FrontierEval& ev = evals_[size_t(s.frontier)];
    if (ev.state != FrontierState::Blocked && ev.state != FrontierState::NoViewpoint) {
      continue;
    }
    const int32_t sx = s.cell.x - pg.origin_x;
    const int32_t sy = s.cell.y - pg.origin_y;
    // Nearest reachable cell: the first one along each ray, whatever lies between.
    double near = kInf;
    int64_t near_i = -1;
    for (int32_t k = 0; k < fan_.ray_count(); ++k) {
      for (const RayStep* st = fan_.begin(k); st != fan_.end(k); ++st) {
        if (st->dist_cells >= near || st->dist_cells > p_.view_range_cells) break;
        const int32_t x = sx + st->dx;
        const int32_t y = sy + st->dy;
        if (x < 0 || y < 0 || x >= pg.width || y >= pg.height) break;
        const int64_t i = int64_t(y) * pg.width + x;
        if (field_.cost(i) != kUnreached) {
          near = st->dist_cells;
          near_i = i;
          break;
        }
      }
    }
    if (near_i < 0) continue;
    const Cell near_cell{pg.origin_x + int32_t(near_i % pg.width),
                         pg.origin_y + int32_t(near_i / pg.width)};
    // A Blocked frontier is in sight through a gap the inflated grid closes: from its nearest
    // place the robot may try the gap itself (the firmware's avoidance sees the real one).
    const bool probe = ev.state == FrontierState::Blocked && mem.probed.get(s.cell) == 0 &&
                       probe_ok(near_cell, s.cell);
    if (mem.approached.at(near_i) != 0) {
      ev.approached = true;  // the robot has been there (or tried to go there) already
      if (!probe) continue;
    }
    const uint32_t c = field_.cost(near_i);
    ViewGoal g;
    g.valid = true;
    g.approach = true;
    g.probe = probe;
    g.frontier = s.frontier;
    g.viewpoint = near_i;
    g.viewpoint_cell = near_cell;
    g.target = s.cell;
    g.path_m = double(c) * res_m / kStepCost;
    if (c < best_cost) {
      best_cost = c;
      goal = g;
    }
    if (s.frontier == keep && c < kept_cost) {
      kept_cost = c;
      kept = g;
    }
  }
  if (kept.valid && double(kept_cost) <= double(best_cost) + hysteresis_cells * kStepCost) {
    return kept;
  }
  return goal;
}

}  // namespace hm::mapping
