/// @file
/// Viewpoint search (see viewpoints.hpp; the reasoning is at the end of this file).
#include "hm/bridge/mapping/viewpoints.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "hm/bridge/geometry/geometry.hpp"

namespace hm::mapping {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

const char* state_name(FrontierState s) {
  switch (s) {
    case FrontierState::Goal:
      return "goal";
    case FrontierState::Reachable:
      return "reachable";
    case FrontierState::Unevaluated:
      return "unevaluated";
    case FrontierState::Blocked:
      return "blocked";
    case FrontierState::NoViewpoint:
      return "no_viewpoint";
    case FrontierState::LookedAt:
      return "looked_at";
    case FrontierState::GivenUp:
      return "given_up";
    case FrontierState::Shallow:
      return "shallow";
    case FrontierState::Small:
      break;
  }
  return "small";
}

ViewpointSearch::ViewpointSearch(const ViewpointParams& p)
    : p_(p), fan_(std::max(1, static_cast<int32_t>(std::ceil(p.view_range_cells))), p.rays) {}

bool ViewpointSearch::unknown_beyond(const ClassGridView& g, Cell c) const {
  static const int32_t kDirs8[8][2] = {{1, 0}, {-1, 0}, {0, 1},  {0, -1},
                                       {1, 1}, {1, -1}, {-1, 1}, {-1, -1}};
  for (const auto& d : kDirs8) {
    int32_t k = 1;
    while (k <= p_.min_depth_cells &&
           g.at(Cell{c.x + k * d[0], c.y + k * d[1]}) == CellClass::Unknown) {
      ++k;
    }
    if (k > p_.min_depth_cells) return true;
  }
  return false;
}

void ViewpointSearch::add_entry(int64_t cell, int32_t sample) {
  int32_t& h = head_[size_t(cell)];
  // Entries of one frontier are added together, so a repeat for this cell is at the list head.
  if (h >= 0 &&
      samples_[size_t(entries_[size_t(h)].sample)].frontier == samples_[size_t(sample)].frontier) {
    return;
  }
  if (h < 0) {
    touched_.push_back(cell);
  }
  entries_.push_back(Entry{sample, h});
  h = int32_t(entries_.size() - 1);
}

void ViewpointSearch::cast(SightGrid& sight, const CostGrid& cost, int32_t sample) {
  const Sample& s = samples_[size_t(sample)];
  const ClassGridView& g = sight.grid();
  const int32_t sx = s.cell.x - g.origin_x;
  const int32_t sy = s.cell.y - g.origin_y;
  const int64_t own = int64_t(sy) * g.width + sx;
  if (cost.grid.blocked[size_t(own)] == 0) {
    add_entry(own, sample);  // standing on the frontier cell is the classic frontier goal
  }
  for (int32_t k = 0; k < fan_.ray_count(); ++k) {
    RayWalk walk(sight);
    for (const RayStep* st = fan_.begin(k); st != fan_.end(k); ++st) {
      if (st->dist_cells > s.need_cells) break;
      const int32_t x = sx + st->dx;
      const int32_t y = sy + st->dy;
      const Sight seen = walk.step(x, y);
      if (seen == Sight::Blocked) break;
      if (seen == Sight::Unknown) continue;
      has_sight_[size_t(s.frontier)] = 1;
      const int64_t i = int64_t(y) * g.width + x;
      if (cost.grid.blocked[size_t(i)] == 0) {
        add_entry(i, sample);
      }
    }
  }
}

void ViewpointSearch::collect(const std::vector<Frontier>& frontiers, SightGrid& sight,
                              const CostGrid& cost, const ViewMemory& mem, double res_m,
                              const KeepGoal& keep, bool visits) {
  const ClassGridView& g = sight.grid();
  const size_t n_cells = cost.grid.blocked.size();
  if (head_.size() != n_cells) {
    head_.assign(n_cells, -1);
  } else {
    for (const int64_t i : touched_) head_[size_t(i)] = -1;
  }
  touched_.clear();
  samples_.clear();
  entries_.clear();
  evals_.assign(frontiers.size(), FrontierEval{});
  bonus_m_.assign(frontiers.size(), 0.0);
  has_sight_.assign(frontiers.size(), 0);
  visit_.assign(frontiers.size(), 0);
  std::vector<Cell> chosen;
  for (size_t f = 0; f < frontiers.size(); ++f) {
    const std::vector<Cell>& cells = frontiers[f].cells;
    FrontierEval& ev = evals_[f];
    if (cells.size() < p_.min_frontier_cells) {
      continue;  // Small
    }
    size_t given = 0;
    size_t open = 0;
    size_t deep = 0;
    std::vector<uint8_t> tries;
    tries.reserve(cells.size());
    open_.clear();
    visit_cells_.clear();
    for (const Cell& c : cells) {
      const int64_t i = g.index_of(c);
      const uint8_t l = mem.looked.at(i);
      given += mem.tries.at(i) >= p_.max_tries ? 1u : 0u;
      const bool d = unknown_beyond(g, c);
      deep += d ? 1u : 0u;
      if (d && !exhausted(l)) {
        ++open;
        open_.push_back(c);
      } else if (d && visits && mem.stood.at(i) == 0 && mem.tries.at(i) < p_.max_tries &&
                 cost.grid.blocked[size_t(i)] == 0 && cost.penalty[size_t(i)] == 0) {
        // In the open only (beyond the penalty band): a cell along a wall is a sliver the
        // sonar meets at a slant, and standing there means touching what is not mapped yet.
        visit_cells_.push_back(c);
      }
      tries.push_back(mem.tries.at(i));
      if (l != 255 && (ev.looked_from_cells < 0.0 || l < ev.looked_from_cells)) {
        ev.looked_from_cells = l;
      }
    }
    std::nth_element(tries.begin(), tries.begin() + long(tries.size() / 2), tries.end());
    ev.tries = tries[tries.size() / 2];
    if (2 * given >= cells.size()) {
      ev.state = FrontierState::GivenUp;
      continue;
    }
    if (deep == 0) {
      ev.state = FrontierState::Shallow;
      continue;
    }
    if (open == 0 && visit_cells_.empty()) {
      ev.state = FrontierState::LookedAt;
      continue;
    }
    ev.state = FrontierState::NoViewpoint;
    // Looked at, still deep (visits): stand on it, the viewpoint being the cell itself (need 0).
    const bool visit = open == 0;
    visit_[f] = visit ? 1 : 0;
    const std::vector<Cell>& from = visit ? visit_cells_ : open_;
    if (!visit) {
      bonus_m_[f] = std::min(p_.size_bonus_cap_m, p_.size_weight * double(open) * res_m);
    }
    // Samples: cells at least `spacing` apart (Chebyshev), the kept goal's target first.
    const double spacing = std::max(p_.sample_spacing_cells, double(cells.size()) / p_.max_samples);
    chosen.clear();
    if (!visit && int32_t(f) == keep.frontier && !exhausted(mem.looked.get(keep.target)) &&
        g.at(keep.target) == CellClass::Free && unknown_beyond(g, keep.target)) {
      chosen.push_back(keep.target);
    }
    for (const Cell& c : from) {
      if (int32_t(chosen.size()) >= p_.max_samples) break;
      bool far = true;
      for (const Cell& q : chosen) {
        far = far && std::max(std::abs(q.x - c.x), std::abs(q.y - c.y)) >= spacing;
      }
      if (far) chosen.push_back(c);
    }
    for (const Cell& c : chosen) {
      const uint8_t l = mem.looked.get(c);
      const double need = visit      ? 0.0
                          : l == 255 ? p_.view_range_cells
                                     : std::min(p_.view_range_cells, p_.shrink * double(l));
      samples_.push_back(Sample{c, int32_t(f), need});
      cast(sight, cost, int32_t(samples_.size() - 1));
    }
  }
}

ViewGoal ViewpointSearch::evaluate(const std::vector<Frontier>& frontiers, SightGrid& sight,
                                   const CostGrid& cost, const ViewMemory& mem, Cell robot,
                                   double heading_rad, double res_m, const KeepGoal& keep,
                                   bool visits) {
  collect(frontiers, sight, cost, mem, res_m, keep, visits);
  double max_bonus = 0.0;
  size_t waiting = 0;  // frontiers with candidate viewpoints not reached yet
  std::vector<uint8_t> has_entry(frontiers.size(), 0);
  for (const int64_t i : touched_) {
    for (int32_t e = head_[size_t(i)]; e >= 0; e = entries_[size_t(e)].next) {
      const int32_t f = samples_[size_t(entries_[size_t(e)].sample)].frontier;
      if (has_entry[size_t(f)] == 0) {
        has_entry[size_t(f)] = 1;
        ++waiting;
        max_bonus = std::max(max_bonus, bonus_m_[size_t(f)]);
      }
    }
  }
  field_.reset(cost, robot);
  const PlannerGrid& pg = cost.grid;
  const double margin = keep.frontier >= 0 ? p_.hysteresis_m : 0.0;
  double best = kInf;
  int32_t best_f = -1;
  bool stopped = false;
  int64_t i = 0;
  uint32_t c = 0;
  while (waiting > 0) {
    if (!field_.next(i, c)) break;
    const double path_m = double(c) * res_m / kStepCost;
    if (path_m - max_bonus > best + margin) {
      stopped = true;
      break;
    }
    for (int32_t e = head_[size_t(i)]; e >= 0; e = entries_[size_t(e)].next) {
      const Sample& s = samples_[size_t(entries_[size_t(e)].sample)];
      FrontierEval& ev = evals_[size_t(s.frontier)];
      if (ev.viewpoint >= 0) continue;  // the first one settled is its cheapest
      const Cell v{pg.origin_x + int32_t(i % pg.width), pg.origin_y + int32_t(i / pg.width)};
      const Cell to = v == robot ? s.cell : v;
      const double turn =
          to == robot
              ? 0.0
              : std::abs(geo::wrap_rad(std::atan2(double(to.y - robot.y), double(to.x - robot.x)) -
                                       heading_rad));
      ev.viewpoint = i;
      ev.target = s.cell;
      ev.path_m = path_m;
      ev.score_m = path_m + p_.turn_cost_m_per_rad * turn - bonus_m_[size_t(s.frontier)];
      ev.state = FrontierState::Reachable;
      --waiting;
      if (ev.score_m < best) {
        best = ev.score_m;
        best_f = s.frontier;
      }
    }
  }
  // Candidates not met: the search stopped at a better goal (unevaluated), or the field ran out
  // (their viewpoints lie where the robot cannot go: blocked).
  for (size_t f = 0; f < evals_.size(); ++f) {
    FrontierEval& ev = evals_[f];
    if (ev.state != FrontierState::NoViewpoint) continue;
    if (visit_[f] != 0 && has_entry[f] == 0) {
      ev.state = FrontierState::LookedAt;  // nowhere in the open to stand on it
    } else if (has_entry[f] != 0) {
      ev.state = stopped ? FrontierState::Unevaluated : FrontierState::Blocked;
    } else if (has_sight_[f] != 0) {
      ev.state = FrontierState::Blocked;
    }
  }
  return choose(cost, res_m, best, best_f, keep);
}

ViewGoal ViewpointSearch::choose(const CostGrid& cost, double res_m, double best, int32_t best_f,
                                 const KeepGoal& keep) {
  ViewGoal goal;
  int32_t f = best_f;
  if (keep.frontier >= 0 && size_t(keep.frontier) < evals_.size() &&
      evals_[size_t(keep.frontier)].state == FrontierState::Reachable &&
      evals_[size_t(keep.frontier)].score_m <= best + p_.hysteresis_m) {
    f = keep.frontier;
  }
  if (f < 0) {
    return goal;
  }
  FrontierEval& ev = evals_[size_t(f)];
  ev.state = FrontierState::Goal;
  int64_t vp = ev.viewpoint;
  Cell target = ev.target;
  if (f == keep.frontier && keep.viewpoint >= 0 && size_t(keep.viewpoint) < head_.size() &&
      keep.viewpoint != vp && field_.cost(keep.viewpoint) != kUnreached &&
      double(field_.cost(keep.viewpoint)) * res_m / kStepCost <=
          ev.path_m + 0.5 * p_.hysteresis_m) {
    for (int32_t e = head_[size_t(keep.viewpoint)]; e >= 0; e = entries_[size_t(e)].next) {
      const Sample& s = samples_[size_t(entries_[size_t(e)].sample)];
      if (s.frontier == f) {
        vp = keep.viewpoint;
        target = s.cell;
        break;
      }
    }
  }
  const PlannerGrid& pg = cost.grid;
  goal.valid = true;
  goal.visit = visit_[size_t(f)] != 0;
  goal.frontier = f;
  goal.viewpoint = vp;
  goal.viewpoint_cell =
      Cell{pg.origin_x + int32_t(vp % pg.width), pg.origin_y + int32_t(vp / pg.width)};
  goal.target = target;
  goal.path_m = ev.path_m;
  return goal;
}

}  // namespace hm::mapping

// Design notes.
// Viewpoints instead of frontier cells as goals. A frontier cell is where the map stops, not where
// the robot should stand: one next to a wall, in a door the inflated grid closes, or seen through a
// hole in a mapped wall, has no reachable free cell on it, and the old rule (plan to the frontier's
// nearest reachable cell, else mark it unreachable for good) declared exploration done with rooms
// left behind doors. Here each frontier is sampled (a dozen cells at most), rays are cast from the
// samples through cells a beam passes (sight.hpp), and every reachable cell in view range along
// them is a candidate; one Dijkstra from the robot, run in increasing cost, meets the candidates
// cheapest first, so the first candidate met for a frontier is its cheapest viewpoint. Useful
// viewpoints. A frontier that stays a frontier after being looked at (a wall the beam meets at
// grazing incidence, a hole in a mapped wall, a specular corner) must not hold the robot: a
// viewpoint is useful only when it is closer than shrink * the closest look so far, so each cell
// gets a handful of ever closer looks and is then done with, except for one visit (the robot
// stands on it, explorer.cpp's notes say why). Looks are recorded from where the robot actually was
// (mark_looked), not from where it was sent. Shallow frontiers. Most frontier cells of a sonar map
// are not at the edge of unexplored space but at a sliver of Unknown one or two cells thick between
// the free floor and a wall (the beam meets walls at a slant and leaves their surface unresolved)
// or around speckle. A cell counts as a frontier worth looking at only with at least
// min_depth_cells Unknown cells in a row beyond it along one of the eight grid directions; a
// frontier with none is left as shallow. Early stop. Scores are path - bonus + turn with bonus <=
// max_bonus and turn >= 0, so a candidate settled at path p scores at least p - max_bonus; once
// that exceeds the best score plus the hysteresis margin nothing later can win or be kept, and the
// search stops. When no frontier has a useful reachable viewpoint the field is complete, which the
// approach step and "done" rely on. Hysteresis. The kept goal's frontier wins unless another scores
// hysteresis_m better, and within it the kept viewpoint wins unless it costs half that more: two
// nearly equal goals do not make the robot swing between them as their scores trade places by a
// cell.
