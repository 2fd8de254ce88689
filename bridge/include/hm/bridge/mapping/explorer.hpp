/// @file
/// Exploration strategies behind one interface: frontier-based (goals are viewpoints of frontiers,
/// viewpoints.hpp; progress watched and recovered, explore_watch.hpp) and the thesis's DFS baseline
/// (8-neighbour coarse cells at robot size, clockwise priority, backtracking), which finishes with
/// the same viewpoint rule so that both stop on the same condition.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "hm/bridge/mapping/explore_watch.hpp"
#include "hm/bridge/mapping/frontiers.hpp"
#include "hm/bridge/mapping/global_map.hpp"
#include "hm/bridge/mapping/planner.hpp"
#include "hm/bridge/mapping/viewpoints.hpp"

namespace hm::mapping {

/// Result of one exploration step.
struct ExploreStep {
  bool done = false;               ///< true: nothing left to explore (see reason)
  Point2 waypoint;                 ///< next waypoint (world m) when !done
  std::vector<Point2> waypoints;   ///< the remaining simplified path (first = waypoint)
  std::string reason;              ///< human-readable state, e.g. "no reachable frontier left"
  bool has_final_heading = false;  ///< turn to final_heading_rad on reaching the last waypoint
  double final_heading_rad = 0.0;  ///< world rad, CCW from +x (a turn in place when the only
                                   ///< waypoint is where the robot stands)
};

/// One frontier as the explorer last judged it.
struct FrontierReport {
  Point2 centroid;  ///< world m
  std::size_t cells = 0;
  FrontierState state = FrontierState::Small;
  double looked_from_m = -1.0;  ///< closest look at one of its cells (m); -1 never
  uint8_t tries = 0;            ///< give-ups (median over its cells)
  bool approached = false;      ///< the robot went to the nearest reachable place to it
};

/// The explorer's account: its state, the frontiers of the last plan and why each is or is not a
/// goal, and how often it had to recover.
struct ExplorationSummary {
  bool done = false;
  std::string reason;
  std::vector<FrontierReport> frontiers;  ///< last plan's frontiers of at least the minimum size
  uint32_t plans = 0;
  uint32_t sweeps = 0;  ///< turns in place (recoveries and the sweeps before "done")
  uint32_t back_offs = 0;
  uint32_t goals_given_up = 0;
  uint32_t narrow_plans = 0;  ///< plans whose goal needed the narrower inflation margin
  uint32_t wide_plans = 0;    ///< plans made with the wider margin after a back-off
  uint32_t approaches = 0;    ///< goals that were a no-viewpoint frontier's nearest place
  uint32_t visits = 0;        ///< goals that stood on a looked-at frontier still unknown beyond
};

/// The summary as JSON: {"done", "reason", "plans", "sweeps", ..., "left": {state: count},
/// "frontiers": [{"x_m", "y_m", "cells", "state", "looked_from_m", "tries", "approached"}]}.
nlohmann::ordered_json summary_json(const ExplorationSummary& s);

/// Exploration strategy. step() is called with the current fused pose whenever the bridge wants
/// a new target; it reads the map (and drains its class-change log).
class Explorer {
 public:
  virtual ~Explorer() = default;
  /// Next waypoint for a robot at pose, or done.
  virtual ExploreStep step(GlobalMap& map, const Pose2& pose) = 0;
  /// Strategy name ("frontier" or "dfs").
  virtual std::string name() const = 0;
  /// The explorer's account of frontiers and recoveries; null when it keeps none.
  virtual const ExplorationSummary* summary() const { return nullptr; }
};

/// Frontier explorer parameters (metres, radians; plans are the bridge's 1 s planning periods).
struct FrontierExplorerConfig {
  double robot_radius_m = 0.10;  ///< the robot's radius (its footprint is cleared each step)
  /// Firmware HIMM counts at least this are obstacles for planning and sight (0 = log-odds layer
  /// only). 7 is the count at which the firmware's own clearing stops (three +3 hits): one or two
  /// hits are mostly the sonar arc's smear, which the log-odds layer explains away; as obstacles
  /// they closed doors and gaps between table legs once the firmware stopped wearing them down.
  uint8_t himm_obstacle_count = 7;
  double margin_cells = 0.5;         ///< inflation beyond the radius: an Occupied cell's half-width
  double narrow_margin_cells = 0.0;  ///< tried when nothing is reachable at margin_cells
  double wide_margin_cells = 1.5;    ///< used for wide_plans plans after a back-off
  double soft_band_m = 0.25;      ///< penalty band beyond the blocked radius (paths keep central)
  uint8_t soft_penalty = 20;      ///< extra cost at the blocked edge (20: a cell there costs three)
  double sight_gap_m = 0.20;      ///< a beam passes only gaps at least this wide (robot width)
  double sight_unknown_m = 0.10;  ///< and unknown runs at most this long (speckle, not regions)
  double look_unknown_m = 0.5;    ///< a look is recorded this far into an unknown region
  double view_range_m = 1.0;      ///< farthest useful look; also at most the map's no-echo
                                  ///< free limit minus min_clear_beyond_m
  double min_clear_beyond_m = 0.5;  ///< a look must clear at least this much beyond the frontier
  double min_view_m = 0.5;          ///< a cell looked at from closer than this / shrink is done
                                    ///< (the firmware keeps about 0.5 m from what is ahead)
  double shrink = 0.5;              ///< a new look must be closer than shrink * the closest so far
  std::size_t min_frontier_cells = 3;  ///< smaller frontiers are ignored (sensor speckle)
  double min_depth_m = 0.15;           ///< Unknown beyond a frontier cell thinner than this is a
                                       ///< sliver (a wall's unresolved surface), not worth a look
  double size_weight = 0.5;            ///< score = path - size_weight * open length (capped) + turn
  double size_bonus_cap_m = 2.0;
  double turn_cost_m_per_rad = 0.1;   ///< cruise speed / turn rate of the thesis robot, rounded up
  double hysteresis_m = 0.5;          ///< another goal must score this much better to replace one
  uint8_t max_tries = 2;              ///< a frontier is given up after this many failed goals
  SonarRing ring;                     ///< which directions a look covers
  std::size_t max_waypoints = 8;      ///< waypoints per plan
  int32_t stall_plans = 10;           ///< plans without progress before a recovery
  double min_gain_m2 = 0.1;           ///< area newly known that counts as progress
  double sweep_turn_rad = 1.0471976;  ///< 60 deg per sweep: more than the 45 deg between sonar
                                      ///< axes, so every direction passes a free cone
  int32_t final_sweeps = 1;           ///< sweeps in place that found nothing new before declaring
                                      ///< done (one that gained min_gain_m2 does not count)
  double back_off_m = 0.3;            ///< back-off distance along the trail
  int32_t wide_plans = 20;
  double reach_m = 0.1;             ///< a recovery's point is reached within this (firmware: 60 mm)
  double arrive_m = 0.2;            ///< a viewpoint counts as visited within this
  double arrive_approach_m = 0.35;  ///< a no-viewpoint frontier's nearest place (next to an
                                    ///< obstacle, which the firmware keeps away from) within this
  double approach_radius_m = 1.0;   ///< places this close to one approached count as approached
  double passed_radius_m = 0.5;     ///< and so do places this close to where the robot has been
  double visit_radius_m = 0.05;     ///< frontier cells this close to the robot's centre were
                                    ///< stood on (less than its cleared footprint)
  double visit_overshoot_m = 0.3;   ///< a visit drives this far beyond the frontier cell
  double probe_radius_m = 0.5;      ///< frontier cells this close to a probe's target are done with
  int32_t max_fruitless_approaches =
      3;  ///< approaches stop after this many in a row led to no
          ///< viewpoint (the obstacle was a wall, not a smeared door)
};

/// Frontier-based exploration on viewpoints. Each step: clear the robot's footprint, update the
/// frontiers incrementally, record what the robot looks at from where it stands, then go to the
/// best frontier's cheapest useful viewpoint (score: path cost + turn - size bonus, with
/// hysteresis), trying the nominal, then the narrower inflation margin; with no viewpoint anywhere,
/// go to the nearest reachable place of a frontier not approached yet; with nothing left, sweep in
/// place final_sweeps times and then report done. Without progress for stall_plans plans it
/// sweeps, then backs off (and plans wider for a while), then gives the goal up.
class FrontierExplorer : public Explorer {
 public:
  /// Builds the explorer (cfg values must be positive).
  explicit FrontierExplorer(const FrontierExplorerConfig& cfg = FrontierExplorerConfig{});
  /// See the class comment; done carries "no reachable frontier left" and the frontiers left.
  ExploreStep step(GlobalMap& map, const Pose2& pose) override;
  /// "frontier".
  std::string name() const override { return "frontier"; }
  /// The summary of the last step.
  const ExplorationSummary* summary() const override { return &summary_; }
  /// Frontiers seen at the last step (all sizes, canonical order).
  const std::vector<Frontier>& frontiers() const { return frontiers_; }
  /// Frontiers of the last step that are not goals for now: no viewpoint, blocked, given up.
  std::size_t unreachable_count() const;

 private:
  static constexpr double kHeadingTolRad = 0.35;  ///< 20 deg: facing a target / a sweep finished
  void prepare(GlobalMap& map, const Pose2& pose);
  void note_arrival(const Pose2& pose);
  ViewGoal plan(Cell robot, const Pose2& pose);
  KeepGoal keep_goal() const;
  double distance_cells(Cell robot, int32_t frontier) const;
  int64_t goal_id(const ViewGoal& g);
  void mark_approached(Cell at, double radius_m);
  /// Moves the last of wps (a visit's frontier cell) up to visit_overshoot_m further along the
  /// last leg, stopping where the robot's disc would hold an Occupied cell.
  void overshoot(const Pose2& pose, std::vector<Point2>& wps) const;
  /// True when the segment between the centres of from and to is at least the robot's width
  /// clear of solid Occupied cells (obst_view_) all along: a probe may try it.
  bool probe_passable(Cell from, Cell to) const;
  /// Marks trodden_ on the line from the last step's robot cell to robot (not across a jump of
  /// more than a metre: a pose correction, not a drive).
  void tread(Cell robot);
  /// Unblocks the trodden cells in cost_ (with the soft penalty): the robot fitted there.
  void open_trodden();
  /// Sets layer to 1 on the cells within radius_m of at.
  void mark_disc(Cell at, double radius_m, CellLayer<uint8_t>& layer);
  double p_hysteresis_cells() const { return cfg_.hysteresis_m / res_m_; }
  int32_t frontier_at(Cell c) const;
  ExploreStep goal_step(const ViewGoal& g, const Pose2& pose);
  ExploreStep recovery_step(const RecoveryCommand& rc);
  bool escalate(const ViewGoal& g, const Pose2& pose);
  ExploreStep done_step();
  void summarise();
  Point2 map_centre(Cell c) const { return Point2{(c.x + 0.5) * res_m_, (c.y + 0.5) * res_m_}; }

  FrontierExplorerConfig cfg_;
  double res_m_ = 0.0;
  std::unique_ptr<ViewpointSearch> search_;
  RayFan look_fan_;
  IncrementalFrontiers tracker_;
  uint64_t geometry_version_ = ~uint64_t(0);
  std::vector<Frontier> frontiers_;
  ClassGridView view_{};
  std::vector<uint8_t> obstacles_;  ///< view_ with the firmware's HIMM hits as Occupied
  ClassGridView obst_view_{};
  ViewMemory mem_;
  SightGrid sight_;
  std::vector<uint8_t> clearance_;
  CostGrid cost_;
  CellLayer<uint8_t> ever_known_{0};
  CellLayer<uint8_t> swept_{0};    ///< 1 under the robot's body at some step: never an obstacle
  CellLayer<uint8_t> trodden_{0};  ///< 1 on the line the robot's centre drove: never blocked
  Cell last_robot_{};
  bool has_last_robot_ = false;
  int64_t known_cells_ = 0;  ///< cells ever known: grows only, so map flicker is no progress
  ProgressWatch watch_;
  Recovery recovery_;
  PoseTrail trail_;
  bool has_goal_ = false;
  bool goal_approach_ = false;
  bool goal_probe_ = false;
  Cell goal_target_{};
  Cell goal_viewpoint_{};
  double goal_heading_rad_ = 0.0;
  int32_t arrived_plans_ = 0;
  int32_t level_ = 0;
  int32_t wide_left_ = 0;
  int32_t final_sweeps_done_ = 0;
  int64_t final_sweep_known_ = 0;  ///< known_cells_ when the last final sweep started
  int32_t fruitless_approaches_ = 0;
  int32_t last_visit_frontier_ = -1;
  bool sensing_ = false;  ///< the map has had sonar readings (visits need them, see plan())  ///<
                          ///< frontier of the last plan's visit goal (-1: none)
  bool approach_done_ = false;  ///< an approach ended; the next plan judges whether it paid
  struct RecentGoal {
    int64_t id;
    Cell target;
    bool approach;
  };
  std::vector<RecentGoal> recent_goals_;
  int64_t goal_ids_ = 0;
  ExplorationSummary summary_;
};

/// DFS explorer parameters.
struct DfsExplorerConfig {
  double coarse_cell_m = 0.30;      ///< coarse cell edge (about the robot's size)
  double reach_tolerance_m = 0.12;  ///< waypoint reached when closer than this (above the
                                    ///< firmware's 60 mm goal_reach_mm, or the robot stops short)
  double min_free_fraction = 0.5;   ///< coarse cell traversable when no fine cell is Occupied and
                                    ///< at least this fraction of its fine cells is Free
  int max_steps_per_target = 30;    ///< steps (plans) spent on one target before it is given up
                                    ///< as unreachable (the firmware's avoidance keeps it away)
  FrontierExplorerConfig finish;    ///< the viewpoint rule run when the stack is empty (defaults:
                                    ///< the frontier explorer's, with no size bonus: nearest first)
  DfsExplorerConfig() { finish.size_weight = 0.0; }
};

/// The thesis's DFS baseline on coarse cells (coarse cell (i, j) covers world
/// [i*c, (i+1)*c) x [j*c, (j+1)*c)). On arriving at a cell it tries the 8 neighbours clockwise
/// from north (N, NE, E, SE, S, SW, W, NW), moves to the first unvisited traversable one (a
/// diagonal needs both side cells traversable), and backtracks along its stack when none is
/// left. The start cell counts as traversable. When the stack is empty it finishes with the
/// frontier explorer's viewpoint rule (nearest useful viewpoint first), restarting the DFS from
/// any coarse cell it passes that has an unvisited traversable neighbour; done when that rule is.
class DfsExplorer : public Explorer {
 public:
  /// Builds the explorer (cfg.coarse_cell_m > 0).
  explicit DfsExplorer(const DfsExplorerConfig& cfg = DfsExplorerConfig{});
  /// The centre of the current target coarse cell until the robot is within reach_tolerance_m of
  /// it, then the next DFS move; a target that turns out not traversable on the way is dropped
  /// (backtrack). With the stack empty, the viewpoint rule's step (see the class comment).
  ExploreStep step(GlobalMap& map, const Pose2& pose) override;
  /// "dfs".
  std::string name() const override { return "dfs"; }
  /// The viewpoint rule's summary (its frontiers are those of its last step).
  const ExplorationSummary* summary() const override { return finish_.summary(); }
  /// Number of coarse cells visited so far.
  std::size_t visited_count() const { return visited_.size(); }
  /// Visited coarse cells.
  const std::set<std::pair<int32_t, int32_t>>& visited() const { return visited_; }
  /// True when coarse cell (i, j) is traversable in map.
  bool traversable(const GlobalMap& map, int32_t i, int32_t j) const;

 private:
  using Coarse = std::pair<int32_t, int32_t>;
  Point2 centre(Coarse c) const;
  Coarse coarse_of(const Pose2& p) const;
  bool dfs_move(const GlobalMap& map, const Pose2& pose, ExploreStep& out);
  bool open_neighbour(const GlobalMap& map, Coarse c) const;

  DfsExplorerConfig cfg_;
  FrontierExplorer finish_;
  std::vector<Coarse> stack_;
  std::set<Coarse> visited_;
  bool started_ = false;
  Coarse target_{0, 0};  // the cell the steps below were spent on
  int target_steps_ = 0;
  std::size_t given_up_ = 0;
};

/// Creates an explorer by name: "frontier" or "dfs" (default configs); nullptr for other names.
std::unique_ptr<Explorer> make_explorer(const std::string& kind);

}  // namespace hm::mapping
