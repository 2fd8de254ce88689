/// @file
/// The thesis's DFS baseline, finished with the frontier explorer's viewpoint rule (explorer.hpp).
#include <cmath>

#include "hm/bridge/mapping/explorer.hpp"

namespace hm::mapping {

namespace {

// Clockwise from north: N, NE, E, SE, S, SW, W, NW.
constexpr int32_t kClockwise[8][2] = {{0, 1},  {1, 1},   {1, 0},  {1, -1},
                                      {0, -1}, {-1, -1}, {-1, 0}, {-1, 1}};

}  // namespace

DfsExplorer::DfsExplorer(const DfsExplorerConfig& cfg) : cfg_(cfg), finish_(cfg.finish) {}

Point2 DfsExplorer::centre(Coarse c) const {
  return Point2{(c.first + 0.5) * cfg_.coarse_cell_m, (c.second + 0.5) * cfg_.coarse_cell_m};
}

DfsExplorer::Coarse DfsExplorer::coarse_of(const Pose2& p) const {
  return Coarse{static_cast<int32_t>(std::floor(p.x_m / cfg_.coarse_cell_m)),
                static_cast<int32_t>(std::floor(p.y_m / cfg_.coarse_cell_m))};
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

bool DfsExplorer::open_neighbour(const GlobalMap& map, Coarse c) const {
  for (const auto& d : kClockwise) {
    const Coarse n{c.first + d[0], c.second + d[1]};
    if (visited_.count(n) != 0 || !traversable(map, n.first, n.second)) continue;
    if (d[0] != 0 && d[1] != 0 &&
        (!traversable(map, c.first + d[0], c.second) ||
         !traversable(map, c.first, c.second + d[1]))) {
      continue;
    }
    return true;
  }
  return false;
}

bool DfsExplorer::dfs_move(const GlobalMap& map, const Pose2& pose, ExploreStep& out) {
  // A target found blocked on the way (new obstacle evidence) is dropped.
  while (stack_.size() > 1 && !traversable(map, stack_.back().first, stack_.back().second)) {
    stack_.pop_back();
  }
  Coarse cur = stack_.back();
  if (cur != target_) {
    target_ = cur;
    target_steps_ = 0;
  }
  if (geo::distance_m(pose, centre(cur)) > cfg_.reach_tolerance_m && stack_.size() > 1 &&
      ++target_steps_ > cfg_.max_steps_per_target) {
    // Not reached in time: unreachable in practice. Count it visited and backtrack from where the
    // robot stands (its neighbours are tried from the previous cell of the stack).
    stack_.pop_back();
    ++given_up_;
    cur = stack_.back();
    target_ = cur;
    target_steps_ = 0;
  }
  if (geo::distance_m(pose, centre(cur)) > cfg_.reach_tolerance_m) {
    out.waypoint = centre(cur);
    out.waypoints.push_back(out.waypoint);
    out.reason = "going to coarse cell";
    return true;
  }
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
    return true;
  }
  stack_.pop_back();
  if (stack_.empty()) {
    return false;
  }
  out.waypoint = centre(stack_.back());
  out.waypoints.push_back(out.waypoint);
  out.reason = "dfs backtrack";
  return true;
}

ExploreStep DfsExplorer::step(GlobalMap& map, const Pose2& pose) {
  if (!started_) {
    const Coarse s = coarse_of(pose);
    stack_.push_back(s);
    visited_.insert(s);
    started_ = true;
  }
  ExploreStep out;
  if (!stack_.empty() && dfs_move(map, pose, out)) {
    return out;
  }
  // The stack is empty: every coarse cell reachable so far is visited. Restart where the robot
  // stands if the map has grown an unvisited neighbour there, else follow the viewpoint rule.
  const Coarse here = coarse_of(pose);
  if (open_neighbour(map, here)) {
    stack_.push_back(here);
    visited_.insert(here);
    if (dfs_move(map, pose, out)) {
      return out;
    }
  }
  out = finish_.step(map, pose);
  const std::string dfs = "every reachable coarse cell visited (" + std::to_string(given_up_) +
                          " given up as unreachable)";
  out.reason = out.done ? out.reason + "; " + dfs : "dfs finish: " + out.reason;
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
// The baseline keeps the thesis's rule for where to go (coarse cells, clockwise from north,
// backtracking along the stack, one straight waypoint at a time that the firmware's obstacle
// avoidance drives) but not its rule for when to stop: an empty stack only says every coarse cell
// that was traversable when it was tried has been visited, not that the map is complete (a coarse
// cell half unknown is not traversable; a door smeared shut by the sonar cone blocks its row).
// Both explorers therefore stop on the frontier explorer's condition (no useful reachable
// viewpoint, every frontier without one approached, final sweeps done), and the comparison of the
// two measures the order in which they go, not when they give up.
