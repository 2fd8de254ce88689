/// @file
/// Frontier and DFS explorers (see explorer.hpp).
#include "hm/bridge/mapping/explorer.hpp"

#include <cmath>
#include <limits>

namespace hm::mapping {

namespace {

double dist_m(const Pose2& p, const Point2& q) { return std::hypot(p.x_m - q.x_m, p.y_m - q.y_m); }

}  // namespace

FrontierExplorer::FrontierExplorer(const FrontierExplorerConfig& cfg) : cfg_(cfg) {}

bool FrontierExplorer::skipped(const Frontier& f) const {
  size_t in = 0;
  for (const Cell& c : f.cells) {
    in += unreachable_cells_.count({c.x, c.y});
  }
  return 2 * in >= f.cells.size();
}

void FrontierExplorer::mark_unreachable(const Frontier& f) {
  for (const Cell& c : f.cells) {
    unreachable_cells_.insert({c.x, c.y});
  }
  ++unreachable_frontiers_;
}

ExploreStep FrontierExplorer::step(GlobalMap& map, const Pose2& pose) {
  const double res = map.resolution_m();
  // The robot stands on free space: clear its footprint (sonars never see under the robot).
  const Cell robot = map.cell_of(pose.x_m, pose.y_m);
  const int32_t rr = static_cast<int32_t>(std::ceil(cfg_.robot_radius_m / res));
  for (int32_t dy = -rr; dy <= rr; ++dy) {
    for (int32_t dx = -rr; dx <= rr; ++dx) {
      const Cell c{robot.x + dx, robot.y + dy};
      const Point2 p = map.centre_of(c);
      if (dist_m(pose, p) <= cfg_.robot_radius_m && map.cell_class(c) != CellClass::Occupied) {
        map.add_logodds(c, map.config().logodds_min - map.logodds(c));
      }
    }
  }
  const ClassGridView view = map.class_view();
  bool overflowed = false;
  const std::vector<Cell> changes = map.take_class_changes(&overflowed);
  if (overflowed || map.geometry_version() != geometry_version_) {
    tracker_.rebuild(view);
    geometry_version_ = map.geometry_version();
  } else {
    tracker_.update(view, changes);
  }
  frontiers_ = tracker_.frontiers();
  const PlannerGrid grid = make_inflated_grid(view, cfg_.robot_radius_m / res, true);
  const std::vector<double> dist = dijkstra_distances(grid, robot);
  for (int attempt = 0; attempt < 2; ++attempt) {
    double best_score = std::numeric_limits<double>::infinity();
    const Frontier* best = nullptr;
    Cell best_cell{};
    double best_dist = 0.0;
    for (const Frontier& f : frontiers_) {
      if (f.cells.size() < cfg_.min_frontier_cells || skipped(f)) {
        continue;
      }
      double d_min = std::numeric_limits<double>::infinity();
      Cell c_min{};
      for (const Cell& c : f.cells) {
        if (!view.contains(c)) {
          continue;
        }
        const double d = dist[size_t(view.index_of(c))];
        if (d < d_min) {
          d_min = d;
          c_min = c;
        }
      }
      if (std::isinf(d_min)) {
        mark_unreachable(f);
        continue;
      }
      const double score = d_min * res - cfg_.size_weight * double(f.cells.size()) * res;
      if (score < best_score) {
        best_score = score;
        best = &f;
        best_cell = c_min;
        best_dist = d_min;
      }
    }
    if (best == nullptr) {
      has_goal_ = false;
      ExploreStep s;
      s.done = true;
      s.reason = "exploration done: no reachable frontier left (" +
                 std::to_string(unreachable_frontiers_) + " unreachable)";
      return s;
    }
    // Progress check: abandon a goal the robot stops approaching.
    const bool same_goal = has_goal_ && std::abs(best_cell.x - goal_.x) <= 3 &&
                           std::abs(best_cell.y - goal_.y) <= 3;
    if (!same_goal || best_dist < best_cost_ - 0.5) {
      no_progress_ = 0;
      best_cost_ = best_dist;
    } else if (++no_progress_ > cfg_.stuck_steps) {
      mark_unreachable(*best);
      has_goal_ = false;
      no_progress_ = 0;
      continue;  // rank again without it
    }
    goal_ = best_cell;
    has_goal_ = true;
    const std::optional<std::vector<Cell>> path = plan_astar(grid, robot, best_cell);
    ExploreStep s;
    const std::vector<Cell> wps =
        path ? simplify_path(grid, *path, cfg_.max_waypoints) : std::vector<Cell>{};
    for (const Cell& c : wps) {
      s.waypoints.push_back(map.centre_of(c));
    }
    if (s.waypoints.empty()) {
      s.waypoints.push_back(map.centre_of(best_cell));
    }
    s.waypoint = s.waypoints.front();
    s.reason = "frontier of " + std::to_string(best->cells.size()) + " cells, path " +
               std::to_string(best_dist * res) + " m";
    return s;
  }
  ExploreStep s;
  s.done = true;
  s.reason = "exploration done: no reachable frontier left (" +
             std::to_string(unreachable_frontiers_) + " unreachable)";
  return s;
}

DfsExplorer::DfsExplorer(const DfsExplorerConfig& cfg) : cfg_(cfg) {}

Point2 DfsExplorer::centre(std::pair<int32_t, int32_t> c) const {
  return Point2{(c.first + 0.5) * cfg_.coarse_cell_m, (c.second + 0.5) * cfg_.coarse_cell_m};
}

bool DfsExplorer::traversable(const GlobalMap& map, int32_t i, int32_t j) const {
  const double c = cfg_.coarse_cell_m;
  const double res = map.resolution_m();
  // Fine cells whose centre lies in the coarse cell.
  const int32_t x0 = static_cast<int32_t>(std::ceil(i * c / res - 0.5));
  const int32_t x1 = static_cast<int32_t>(std::ceil((i + 1) * c / res - 0.5));
  const int32_t y0 = static_cast<int32_t>(std::ceil(j * c / res - 0.5));
  const int32_t y1 = static_cast<int32_t>(std::ceil((j + 1) * c / res - 0.5));
  int32_t free_cells = 0;
  int32_t total = 0;
  for (int32_t y = y0; y < y1; ++y) {
    for (int32_t x = x0; x < x1; ++x) {
      const CellClass k = map.cell_class(Cell{x, y});
      if (k == CellClass::Occupied) {
        return false;
      }
      free_cells += k == CellClass::Free ? 1 : 0;
      ++total;
    }
  }
  return total > 0 && double(free_cells) >= cfg_.min_free_fraction * double(total);
}

ExploreStep DfsExplorer::step(GlobalMap& map, const Pose2& pose) {
  using Coarse = std::pair<int32_t, int32_t>;
  if (!started_) {
    const Coarse s{static_cast<int32_t>(std::floor(pose.x_m / cfg_.coarse_cell_m)),
                   static_cast<int32_t>(std::floor(pose.y_m / cfg_.coarse_cell_m))};
    stack_.push_back(s);
    visited_.insert(s);
    started_ = true;
  }
  ExploreStep out;
  if (stack_.empty()) {
    out.done = true;
    out.reason = "exploration done: every reachable coarse cell visited (" +
                 std::to_string(given_up_) + " given up as unreachable)";
    return out;
  }
  // A target found blocked on the way (new obstacle evidence) is dropped.
  while (stack_.size() > 1 && !traversable(map, stack_.back().first, stack_.back().second)) {
    stack_.pop_back();
  }
  Coarse cur = stack_.back();
  if (cur != target_) {
    target_ = cur;
    target_steps_ = 0;
  }
  if (dist_m(pose, centre(cur)) > cfg_.reach_tolerance_m && stack_.size() > 1 &&
      ++target_steps_ > cfg_.max_steps_per_target) {
    // Not reached in time: unreachable in practice. Count it visited and backtrack from where the
    // robot stands (its neighbours are tried from the previous cell of the stack).
    stack_.pop_back();
    ++given_up_;
    cur = stack_.back();
    target_ = cur;
    target_steps_ = 0;
  }
  if (dist_m(pose, centre(cur)) > cfg_.reach_tolerance_m) {
    out.waypoint = centre(cur);
    out.waypoints.push_back(out.waypoint);
    out.reason = "going to coarse cell";
    return out;
  }
  // Clockwise from north: N, NE, E, SE, S, SW, W, NW.
  static const int32_t kClockwise[8][2] = {{0, 1}, {1, 1}, {1, 0}, {1, -1},
                                          {0, -1}, {-1, -1}, {-1, 0}, {-1, 1}};
  for (const auto& d : kClockwise) {
    const Coarse n{cur.first + d[0], cur.second + d[1]};
    if (visited_.count(n) != 0 || !traversable(map, n.first, n.second)) {
      continue;
    }
    if (d[0] != 0 && d[1] != 0 &&
        (!traversable(map, cur.first + d[0], cur.second) ||
         !traversable(map, cur.first, cur.second + d[1]))) {
      continue;
    }
    stack_.push_back(n);
    visited_.insert(n);
    out.waypoint = centre(n);
    out.waypoints.push_back(out.waypoint);
    out.reason = "dfs forward";
    return out;
  }
  stack_.pop_back();
  if (stack_.empty()) {
    out.done = true;
    out.reason = "exploration done: every reachable coarse cell visited (" +
                 std::to_string(given_up_) + " given up as unreachable)";
    return out;
  }
  out.waypoint = centre(stack_.back());
  out.waypoints.push_back(out.waypoint);
  out.reason = "dfs backtrack";
  return out;
}

std::unique_ptr<Explorer> make_explorer(const std::string& kind) {
  if (kind == "frontier") {
    return std::make_unique<FrontierExplorer>();
  }
  if (kind == "dfs") {
    return std::make_unique<DfsExplorer>();
  }
  return nullptr;
}

}  // namespace hm::mapping

// Design notes.
// Ranking: score = path_m - size_weight * frontier_length_m, where path_m is the Dijkstra distance
// on the inflated grid to the frontier's nearest reachable cell and frontier_length_m its cell
// count times the resolution. Path cost rather than straight-line distance keeps the robot from
// choosing a frontier behind a wall; the size term prefers frontiers that promise more unknown
// area. One Dijkstra per step serves every frontier; A* is then run once, to the chosen cell.
// Unknown cells are blocked for planning (the robot only drives through space it has seen free),
// which is why the footprint is cleared: sonars never observe the cells under the robot, and
// without the clearing a robot that starts in unknown space could not plan at all.
// Remembering unreachable frontiers by their cells (not by an id) survives the relabelling the
// incremental tracker does; a frontier is skipped when at least half its cells are remembered, so
// a frontier that grows into new space is evaluated again.
