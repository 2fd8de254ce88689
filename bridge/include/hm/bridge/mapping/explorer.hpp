/// @file
/// Exploration strategies behind one interface: frontier-based (ranked by size and path cost, A*
/// on the inflated grid, unreachable frontiers remembered) and the thesis's DFS baseline
/// (8-neighbour coarse cells at robot size, clockwise priority, backtracking).
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "hm/bridge/mapping/frontiers.hpp"
#include "hm/bridge/mapping/global_map.hpp"
#include "hm/bridge/mapping/planner.hpp"

namespace hm::mapping {

/// Result of one exploration step.
struct ExploreStep {
  bool done = false;              ///< true: nothing left to explore (see reason)
  Point2 waypoint;                ///< next waypoint (world m) when !done
  std::vector<Point2> waypoints;  ///< the remaining simplified path (first = waypoint)
  std::string reason;             ///< human-readable state, e.g. "no reachable frontier left"
};

/// Exploration strategy. step() is called with the current fused pose whenever the bridge wants
/// a new target; it reads the map (and drains its class-change log).
class Explorer {
 public:
  virtual ~Explorer() = default;
  /// Next waypoint for a robot at pose, or done.
  virtual ExploreStep step(GlobalMap& map, const Pose2& pose) = 0;
  /// Strategy name ("frontier" or "dfs").
  virtual std::string name() const = 0;
};

/// Frontier explorer parameters.
struct FrontierExplorerConfig {
  double robot_radius_m = 0.15;     ///< inflation radius (m)
  std::size_t min_frontier_cells = 3;  ///< smaller frontiers are ignored (sensor speckle)
  double size_weight = 0.5;         ///< score = path_m - size_weight * frontier_length_m
  std::size_t max_waypoints = 8;    ///< waypoints per plan
  int32_t stuck_steps = 40;         ///< step() calls without getting 0.5 cell closer to the same
                                    ///< goal before its frontier is marked unreachable
};

/// Frontier-based exploration. Frontiers are maintained incrementally from the map's class
/// changes; each step ranks reachable frontiers by path cost from a Dijkstra field on the
/// inflated grid (Unknown blocked) minus a size bonus, and plans A* to the best frontier's nearest
/// reachable cell. A frontier with no reachable cell, or one the robot stops approaching, is
/// remembered: its cells go to an unreachable set, and frontiers whose cells are mostly in that set
/// are skipped from then on.
class FrontierExplorer : public Explorer {
 public:
  /// Builds the explorer (cfg values must be positive).
  explicit FrontierExplorer(const FrontierExplorerConfig& cfg = FrontierExplorerConfig{});
  /// Clears the robot's footprint in map (the robot stands on free space; sonars never see under
  /// it), updates the frontiers from map's class changes, and returns the first waypoint of the
  /// plan to the best frontier, or done with "no reachable frontier left".
  ExploreStep step(GlobalMap& map, const Pose2& pose) override;
  /// "frontier".
  std::string name() const override { return "frontier"; }
  /// Frontiers seen at the last step (all sizes, canonical order).
  const std::vector<Frontier>& frontiers() const { return frontiers_; }
  /// How many frontiers have been marked unreachable so far.
  std::size_t unreachable_count() const { return unreachable_frontiers_; }

 private:
  bool skipped(const Frontier& f) const;
  void mark_unreachable(const Frontier& f);

  FrontierExplorerConfig cfg_;
  IncrementalFrontiers tracker_;
  uint64_t geometry_version_ = ~uint64_t(0);
  std::vector<Frontier> frontiers_;
  std::set<std::pair<int32_t, int32_t>> unreachable_cells_;
  std::size_t unreachable_frontiers_ = 0;
  Cell goal_{};
  bool has_goal_ = false;
  double best_cost_ = 0.0;
  int32_t no_progress_ = 0;
};

/// DFS explorer parameters.
struct DfsExplorerConfig {
  double coarse_cell_m = 0.30;     ///< coarse cell edge (about the robot's size)
  double reach_tolerance_m = 0.12; ///< waypoint reached when closer than this (above the
                                   ///< firmware's 60 mm goal_reach_mm, or the robot stops short)
  double min_free_fraction = 0.5;  ///< coarse cell traversable when no fine cell is Occupied and
                                   ///< at least this fraction of its fine cells is Free
  int max_steps_per_target = 30;   ///< steps (plans) spent on one target before it is given up
                                   ///< as unreachable (the firmware's avoidance keeps it away)
};

/// The thesis's DFS baseline on coarse cells (coarse cell (i, j) covers world
/// [i*c, (i+1)*c) x [j*c, (j+1)*c)). On arriving at a cell it tries the 8 neighbours clockwise
/// from north (N, NE, E, SE, S, SW, W, NW), moves to the first unvisited traversable one (a
/// diagonal needs both side cells traversable), and backtracks along its stack when none is
/// left; done when the stack is empty. The start cell counts as traversable.
class DfsExplorer : public Explorer {
 public:
  /// Builds the explorer (cfg.coarse_cell_m > 0).
  explicit DfsExplorer(const DfsExplorerConfig& cfg = DfsExplorerConfig{});
  /// The centre of the current target coarse cell until the robot is within reach_tolerance_m of
  /// it, then the next DFS move; a target that turns out not traversable on the way is dropped
  /// (backtrack). Done when the stack is empty. The map is only read.
  ExploreStep step(GlobalMap& map, const Pose2& pose) override;
  /// "dfs".
  std::string name() const override { return "dfs"; }
  /// Number of coarse cells visited so far.
  std::size_t visited_count() const { return visited_.size(); }
  /// Visited coarse cells.
  const std::set<std::pair<int32_t, int32_t>>& visited() const { return visited_; }
  /// True when coarse cell (i, j) is traversable in map.
  bool traversable(const GlobalMap& map, int32_t i, int32_t j) const;

 private:
  Point2 centre(std::pair<int32_t, int32_t> c) const;

  DfsExplorerConfig cfg_;
  std::vector<std::pair<int32_t, int32_t>> stack_;
  std::set<std::pair<int32_t, int32_t>> visited_;
  bool started_ = false;
  std::pair<int32_t, int32_t> target_{0, 0};  // the cell the steps below were spent on
  int target_steps_ = 0;
  std::size_t given_up_ = 0;
};

/// Creates an explorer by name: "frontier" or "dfs" (default configs); nullptr for other names.
std::unique_ptr<Explorer> make_explorer(const std::string& kind);

}  // namespace hm::mapping
