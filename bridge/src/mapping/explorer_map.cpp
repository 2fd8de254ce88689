/// @file
/// What the frontier explorer reads from the map each step: the robot's footprint cleared, the
/// frontiers updated, the obstacles for planning and sight (log-odds Occupied and the firmware's
/// confident HIMM hits), the clearance and the looks from where the robot stands (see
/// explorer.hpp).
#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "hm/bridge/mapping/explorer.hpp"

namespace hm::mapping {

void FrontierExplorer::prepare(GlobalMap& map, const Pose2& pose) {
  if (!search_) {
    res_m_ = map.resolution_m();
    ViewpointParams vp;
    const double range_m =
        std::min(cfg_.view_range_m, map.config().sonar.free_limit_m - cfg_.min_clear_beyond_m);
    vp.view_range_cells = std::max(1.0, range_m / res_m_);
    vp.min_view_cells = cfg_.min_view_m / res_m_;
    vp.shrink = cfg_.shrink;
    vp.sample_spacing_cells = std::max(1.0, 0.25 / res_m_);
    vp.min_frontier_cells = cfg_.min_frontier_cells;
    vp.min_depth_cells = std::max(1, static_cast<int32_t>(std::lround(cfg_.min_depth_m / res_m_)));
    vp.size_weight = cfg_.size_weight;
    vp.size_bonus_cap_m = cfg_.size_bonus_cap_m;
    vp.turn_cost_m_per_rad = cfg_.turn_cost_m_per_rad;
    vp.hysteresis_m = cfg_.hysteresis_m;
    vp.max_tries = cfg_.max_tries;
    vp.free_path_cells =
        std::max(1, static_cast<int32_t>(std::ceil(map.config().sonar.max_range_m / res_m_)));
    search_ = std::make_unique<ViewpointSearch>(vp);
    watch_ =
        ProgressWatch(std::max<int64_t>(1, std::llround(cfg_.min_gain_m2 / (res_m_ * res_m_))));
    // Looks are recorded as far as the sonar changes the map (its no-echo free limit).
    const int32_t r =
        std::max(1, static_cast<int32_t>(std::ceil(map.config().sonar.free_limit_m / res_m_)));
    look_fan_ = RayFan(r, std::max(16, static_cast<int32_t>(std::ceil(6.2832 * r))));
  }
  // The robot stands on free space: clear its footprint (sonars never see under the robot).
  const Cell robot = map.cell_of(pose.x_m, pose.y_m);
  const int32_t rr = static_cast<int32_t>(std::ceil(cfg_.robot_radius_m / res_m_));
  for (int32_t dy = -rr; dy <= rr; ++dy) {
    for (int32_t dx = -rr; dx <= rr; ++dx) {
      const Cell c{robot.x + dx, robot.y + dy};
      const Point2 p = map.centre_of(c);
      if (geo::distance_m(pose, p) <= cfg_.robot_radius_m &&
          map.cell_class(c) != CellClass::Occupied) {
        map.add_logodds(c, map.config().logodds_min - map.logodds(c));
      }
    }
  }
  view_ = map.class_view();
  bool overflowed = false;
  const std::vector<Cell> changes = map.take_class_changes(&overflowed);
  if (overflowed || map.geometry_version() != geometry_version_) {
    tracker_.rebuild(view_);
    geometry_version_ = map.geometry_version();
  } else {
    tracker_.update(view_, changes);
  }
  frontiers_ = tracker_.frontiers();
  mem_.looked.align(view_);
  mem_.tries.align(view_);
  mem_.approached.align(view_);
  mem_.stood.align(view_);
  mem_.probed.align(view_);
  ever_known_.align(view_);
  swept_.align(view_);
  trodden_.align(view_);
  const size_t n = size_t(view_.width) * size_t(view_.height);
  for (size_t i = 0; i < n; ++i) {
    if (view_.cells[i] != static_cast<uint8_t>(CellClass::Unknown) &&
        ever_known_.at(int64_t(i)) == 0) {
      ever_known_.at(int64_t(i)) = 1;
      ++known_cells_;
    }
  }
  // Obstacles: the log-odds layer's Occupied cells plus the cells the firmware's own HIMM layer
  // holds as hit (its obstacle avoidance steers by that layer, so the robot will not go there).
  obstacles_.assign(view_.cells, view_.cells + n);
  Cell lo;
  Cell hi;
  if (cfg_.himm_obstacle_count > 0 && map.observed_bounds(lo, hi)) {
    const int32_t y0 = std::max(0, lo.y - view_.origin_y);
    const int32_t y1 = std::min(view_.height - 1, hi.y - view_.origin_y);
    const int32_t x0 = std::max(0, lo.x - view_.origin_x);
    const int32_t x1 = std::min(view_.width - 1, hi.x - view_.origin_x);
    for (int32_t y = y0; y <= y1; ++y) {
      for (int32_t x = x0; x <= x1; ++x) {
        const uint8_t code = map.count_code(Cell{view_.origin_x + x, view_.origin_y + y});
        if (code > cfg_.himm_obstacle_count) {  // code = count + 1
          obstacles_[size_t(int64_t(y) * view_.width + x)] =
              static_cast<uint8_t>(CellClass::Occupied);
        }
      }
    }
  }
  sensing_ = map.sonar_readings() > 0;
  // Where the robot's body has been there is nothing to plan round: a door it came through
  // stays open for planning however the sonar smeared its jambs into it.
  for (size_t i = 0; i < n; ++i) {
    if (swept_.at(int64_t(i)) != 0 && obstacles_[i] == static_cast<uint8_t>(CellClass::Occupied)) {
      obstacles_[i] = static_cast<uint8_t>(CellClass::Free);
    }
  }
  obst_view_ = view_;
  obst_view_.cells = obstacles_.data();
  clearance_field(obst_view_, clearance_);
  sight_.reset(obst_view_, cfg_.sight_gap_m / res_m_,
               static_cast<int32_t>(std::floor(cfg_.sight_unknown_m / res_m_ + 1e-9)));
  mark_looked(sight_, look_fan_, robot, pose.theta_rad, cfg_.ring,
              static_cast<int32_t>(std::lround(cfg_.look_unknown_m / res_m_)), mem_.looked);
}

void FrontierExplorer::tread(Cell robot) {
  const Cell a = has_last_robot_ ? last_robot_ : robot;
  has_last_robot_ = true;
  last_robot_ = robot;
  const int32_t dx = robot.x - a.x;
  const int32_t dy = robot.y - a.y;
  const int32_t n = std::max(std::abs(dx), std::abs(dy));
  if (double(n) * res_m_ > 1.0) return;
  for (int32_t k = 0; k <= n; ++k) {
    const Cell c{a.x + (n > 0 ? static_cast<int32_t>(std::lround(double(dx) * k / n)) : 0),
                 a.y + (n > 0 ? static_cast<int32_t>(std::lround(double(dy) * k / n)) : 0)};
    if (view_.contains(c)) trodden_.at(view_.index_of(c)) = 1;
  }
}

void FrontierExplorer::open_trodden() {
  PlannerGrid& pg = cost_.grid;
  const size_t n = pg.blocked.size();
  for (size_t i = 0; i < n; ++i) {
    if (trodden_.at(int64_t(i)) != 0 && pg.blocked[i] != 0) {
      pg.blocked[i] = 0;
      cost_.penalty[i] = std::max(cost_.penalty[i], cfg_.soft_penalty);
    }
  }
}

}  // namespace hm::mapping
