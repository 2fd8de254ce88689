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

bool solid_occupied(const ClassGridView& cls, Cell c) {
  if (cls.at(c) != CellClass::Occupied) return false;
  for (int32_t dy = -1; dy <= 1; ++dy) {
    for (int32_t dx = -1; dx <= 1; ++dx) {
      if ((dx != 0 || dy != 0) && cls.at(Cell{c.x + dx, c.y + dy}) == CellClass::Occupied) {
        return true;
      }
    }
  }
  return false;
}

bool ViewpointSearch::through_known(const CostGrid& cost, const ClassGridView& cls, Cell from,
                                    int64_t& near_i, std::vector<Cell>& path) {
  const PlannerGrid& pg = cost.grid;
  const int32_t fx = from.x - pg.origin_x;
  const int32_t fy = from.y - pg.origin_y;
  if (fx < 0 || fy < 0 || fx >= pg.width || fy >= pg.height) return false;
  const size_t n = size_t(pg.width) * size_t(pg.height);
  if (parent_.size() != n) parent_.assign(n, -2);
  queue_.clear();
  const int64_t start = int64_t(fy) * pg.width + fx;
  parent_[size_t(start)] = -1;
  queue_.push_back(start);
  near_i = -1;
  // Breadth first in rings of equal steps, so the cap is a path length.
  size_t ring_end = queue_.size();
  int32_t steps = 0;
  for (size_t q = 0; q < queue_.size() && near_i < 0; ++q) {
    if (q == ring_end) {
      ring_end = queue_.size();
      if (++steps > p_.free_path_cells) break;
    }
    const int64_t i = queue_[q];
    const int32_t x = int32_t(i % pg.width);
    const int32_t y = int32_t(i / pg.width);
    for (int32_t dy = -1; dy <= 1 && near_i < 0; ++dy) {
      for (int32_t dx = -1; dx <= 1; ++dx) {
        const int32_t nx = x + dx;
        const int32_t ny = y + dy;
        if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= pg.width || ny >= pg.height) {
          continue;
        }
        const int64_t j = int64_t(ny) * pg.width + nx;
        if (parent_[size_t(j)] != -2) continue;
        const Cell c{pg.origin_x + nx, pg.origin_y + ny};
        const CellClass k = cls.at(c);
        if (k == CellClass::Unknown || solid_occupied(cls, c)) continue;
        parent_[size_t(j)] = i;
        queue_.push_back(j);
        if (field_.cost(j) != kUnreached) {
          near_i = j;
          break;
        }
      }
    }
  }
  path.clear();
  if (near_i >= 0) {
    for (int64_t i = near_i; i >= 0; i = parent_[size_t(i)]) {
      path.push_back(
          Cell{pg.origin_x + int32_t(i % pg.width), pg.origin_y + int32_t(i / pg.width)});
    }
  }
  for (const int64_t i : queue_) parent_[size_t(i)] = -2;
  return near_i >= 0;
}

ViewGoal ViewpointSearch::approach(const CostGrid& cost, const ClassGridView& cls,
                                   const ViewMemory& mem, double res_m, int32_t keep,
                                   double hysteresis_cells,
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
    Cell target = s.cell;
    bool passable = false;  // known only for a target on the path through known space
    if (near_i < 0) {
      // Out of view range of every reachable cell: seen through a gap from further away. The
      // path back through known space finds the gap; the probe goes as far along it as is
      // straight and passable (once through, the trodden line keeps the gap open).
      if (!through_known(cost, cls, s.cell, near_i, path_)) continue;
      target = path_.front();
      for (size_t k = path_.size() - 1; k > 0 && !passable; k = k > 4 ? k - 4 : 0) {
        passable = probe_ok(path_.front(), path_[k]);
        if (passable) target = path_[k];
      }
    }
    const Cell near_cell{pg.origin_x + int32_t(near_i % pg.width),
                         pg.origin_y + int32_t(near_i / pg.width)};
    // A Blocked frontier is in sight through a gap the inflated grid closes: from its nearest
    // place the robot may try the gap itself (the firmware's avoidance sees the real one).
    const bool probe = ev.state == FrontierState::Blocked && target != near_cell &&
                       mem.probed.get(target) == 0 && (passable || probe_ok(near_cell, target));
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
    g.target = target;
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
