/// @file
/// Viewpoints of frontiers. A viewpoint of a frontier cell is a free pose on the cost grid from
/// which the cell is within view range and in sight (sight.hpp); it is useful while it is closer
/// than the closest look so far times a shrink factor, so that every new look at a cell that stays
/// a frontier is a better one. ViewpointSearch ranks the frontiers of one plan by the cost of
/// their cheapest useful viewpoint and says, for each frontier, why it is or is not a goal.
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hm/bridge/mapping/cell_layer.hpp"
#include "hm/bridge/mapping/frontiers.hpp"
#include "hm/bridge/mapping/planner_field.hpp"
#include "hm/bridge/mapping/sight.hpp"

namespace hm::mapping {

/// Why a frontier is, or is not, a goal (after one evaluation).
enum class FrontierState : uint8_t {
  Goal,         ///< the chosen goal
  Reachable,    ///< has a reachable useful viewpoint, not chosen
  Unevaluated,  ///< has useful viewpoints, the search stopped before reaching one (a better goal)
  Blocked,      ///< cells in sight exist, none reachable on the cost grid
  NoViewpoint,  ///< no free cell in view range has it in sight (e.g. seen through a leak)
  LookedAt,     ///< looked at from as close as useful; still unknown beyond
  GivenUp,      ///< chosen as a goal and given up max_tries times
  Shallow,      ///< the Unknown beyond is a sliver (min_depth_cells or less): nothing to see
  Small,        ///< fewer cells than min_frontier_cells (sensor speckle)
};

/// Lower-case name of a state ("goal", "reachable", "unevaluated", "blocked", "no_viewpoint",
/// "looked_at", "given_up", "shallow", "small").
const char* state_name(FrontierState s);

/// True when global cell c of cls is Occupied with an Occupied 8-neighbour: part of a wall or an
/// obstacle. A lone Occupied cell does not narrow a gap for a probe (in a doorway seen through
/// sonar noise it is most often a phantom; a real one, a table leg, meets the firmware's
/// avoidance).
bool solid_occupied(const ClassGridView& cls, Cell c);

/// Viewpoint search parameters (distances in cells unless the name says otherwise).
struct ViewpointParams {
  double view_range_cells = 20.0;  ///< farthest useful look
  double min_view_cells = 5.0;     ///< a cell looked at from closer than min_view / shrink is done
  double shrink = 0.5;             ///< a new look must be closer than shrink * the closest so far
  int32_t rays = 32;               ///< rays cast from each frontier sample
  int32_t max_samples = 12;        ///< samples per frontier
  double sample_spacing_cells =
      5;  ///< minimum Chebyshev spacing of samples (more for big frontiers)
  std::size_t min_frontier_cells = 3;
  int32_t min_depth_cells = 3;  ///< Unknown cells in a row beyond a cell that make it worth a look
  double size_weight = 0.5;     ///< score = path - size_weight * open length (capped) + turn
  double size_bonus_cap_m = 2.0;
  double turn_cost_m_per_rad = 0.1;  ///< a turn in place costs this much path per radian
  double hysteresis_m = 0.5;  ///< the current goal is kept unless another scores this much better
  uint8_t max_tries = 2;      ///< a frontier is given up when most of its cells reach this
  /// approach(): how far (steps) the path through known space from a frontier out of view range
  /// to a reachable cell may run: the sonar's range (what it mapped was that near the robot).
  int32_t free_path_cells = 80;
};

/// Per-frontier outcome of one evaluation.
struct FrontierEval {
  FrontierState state = FrontierState::Small;
  double score_m = 0.0;             ///< when Goal or Reachable
  double path_m = 0.0;              ///< path cost to the viewpoint (m, penalties included)
  int64_t viewpoint = -1;           ///< local index of its cheapest useful viewpoint
  Cell target{};                    ///< the frontier cell that viewpoint looks at
  double looked_from_cells = -1.0;  ///< closest look at any of its cells (-1: never)
  bool approached = false;          ///< the robot has been near its nearest reachable place
  uint8_t tries = 0;                ///< median give-ups of its cells
};

/// The chosen goal of one evaluation.
struct ViewGoal {
  bool valid = false;
  bool approach = false;   ///< true: no viewpoint, going to the nearest reachable cell
  bool visit = false;      ///< true: standing on a looked-at frontier cell (viewpoint = target)
  bool probe = false;      ///< an approach to a Blocked frontier: go on from the viewpoint to the
                           ///< target through the gap the sight grid sees (firmware avoidance)
  int32_t frontier = -1;   ///< index into the evaluated frontier list
  int64_t viewpoint = -1;  ///< local index on the cost grid
  Cell viewpoint_cell{};
  Cell target{};  ///< frontier cell to face on arrival
  double path_m = 0.0;
};

/// The goal being kept (hysteresis): its frontier in this plan's list, the cell it looks at and
/// its viewpoint (local index on the cost grid).
struct KeepGoal {
  int32_t frontier = -1;
  Cell target{};
  int64_t viewpoint = -1;
};

/// The explorer's memory per map cell, aligned with the map.
struct ViewMemory {
  CellLayer<uint8_t> looked{255};    ///< closest look (whole cells), 255 = never
  CellLayer<uint8_t> tries{0};       ///< how often a goal on this cell was given up
  CellLayer<uint8_t> approached{0};  ///< 1 near places the robot went to (or gave up going to)
                                     ///< for frontiers without a viewpoint
  CellLayer<uint8_t> stood{0};       ///< 1 where the robot's centre has been (visit radius)
  CellLayer<uint8_t> probed{0};      ///< 1 near frontier cells a probe went for
};

/// Ranks frontiers by their cheapest useful viewpoint. Keeps scratch buffers between calls.
class ViewpointSearch {
 public:
  /// Builds the search (p.rays >= 1, ranges > 0).
  explicit ViewpointSearch(const ViewpointParams& p = ViewpointParams{});
  /// The parameters.
  const ViewpointParams& params() const { return p_; }
  /// Evaluates frontiers (all sizes) for a robot at robot (global cell) heading heading_rad on cost
  /// (res_m metres per cell), with sight on the same class grid and mem aligned with it. keep is
  /// the current goal: another frontier must score hysteresis_m better to replace it, and its
  /// viewpoint is kept while it costs at most half that more than the frontier's cheapest. Fills
  /// evals() and returns the goal (invalid when no frontier has a reachable useful viewpoint; the
  /// distance field is then complete). With visits, a frontier looked at as closely as is useful
  /// that is still deep gets its cells not yet in mem.stood as goals to stand on (the robot's
  /// sonars resolve what a look from further away left unknown); unreached, it stays LookedAt.
  ViewGoal evaluate(const std::vector<Frontier>& frontiers, SightGrid& sight, const CostGrid& cost,
                    const ViewMemory& mem, Cell robot, double heading_rad, double res_m,
                    const KeepGoal& keep, bool visits = false);
  /// After an evaluate() without a goal (same cost grid): the Blocked or NoViewpoint frontier whose
  /// nearest reachable cell (straight-line, within view range) is cheapest to reach, among those
  /// whose nearest cell is not marked in mem.approached; frontier keep (-1: none) wins unless
  /// another is hysteresis_cells cheaper. A Blocked frontier whose nearest cell was approached
  /// already is still a candidate as a probe (ViewGoal::probe) when its sample is not in
  /// mem.probed and probe_ok(nearest cell, sample) holds. A sample with no reachable cell within
  /// view range (a room seen through a door the inflated grid closes) takes the reachable cell
  /// nearest to it along known space of cls (Free cells and lone Occupied ones, up to
  /// free_path_cells steps), and its probe target is the farthest cell back along that path that
  /// probe_ok allows. Invalid when there is none. Completes the distance field first.
  ViewGoal approach(const CostGrid& cost, const ClassGridView& cls, const ViewMemory& mem,
                    double res_m, int32_t keep, double hysteresis_cells,
                    const std::function<bool(Cell, Cell)>& probe_ok);
  /// Outcome per frontier of the last evaluate() (same order as its frontiers).
  const std::vector<FrontierEval>& evals() const { return evals_; }
  /// The distance field of the last evaluate() or approach() (settled as far as it went).
  const DistanceField& field() const { return field_; }
  /// True when cell c is done with: looked at from closer than min_view / shrink.
  bool exhausted(uint8_t looked_cells) const {
    return looked_cells != 255 && p_.shrink * looked_cells <= p_.min_view_cells;
  }

 private:
  struct Sample {
    Cell cell;
    int32_t frontier;
    double need_cells;
  };
  struct Entry {
    int32_t sample;
    int32_t next;
  };
  void collect(const std::vector<Frontier>& frontiers, SightGrid& sight, const CostGrid& cost,
               const ViewMemory& mem, double res_m, const KeepGoal& keep, bool visits);
  void cast(SightGrid& sight, const CostGrid& cost, int32_t sample);
  void add_entry(int64_t cell, int32_t sample);
  bool unknown_beyond(const ClassGridView& g, Cell c) const;
  ViewGoal choose(const CostGrid& cost, double res_m, double best, int32_t best_f,
                  const KeepGoal& keep);

  ViewpointParams p_;
  bool through_known(const CostGrid& cost, const ClassGridView& cls, Cell from, int64_t& near_i,
                     std::vector<Cell>& path);

  RayFan fan_;
  DistanceField field_;
  std::vector<int64_t> parent_;  ///< through_known(): the cell each came from (-1 source, -2 none)
  std::vector<int64_t> queue_;
  std::vector<Cell> path_;  ///< through_known(): from the reachable cell back to the frontier
  std::vector<FrontierEval> evals_;
  std::vector<Sample> samples_;
  std::vector<Entry> entries_;
  std::vector<int32_t> head_;  ///< first entry per local cell, -1 none
  std::vector<int64_t> touched_;
  std::vector<double> bonus_m_;
  std::vector<uint8_t> has_sight_;
  std::vector<Cell> open_;
  std::vector<Cell> visit_cells_;
  std::vector<uint8_t> visit_;  ///< per frontier: sampled for standing on (evaluate with visits)
};

}  // namespace hm::mapping
