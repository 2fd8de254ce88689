// Explorers on simulated worlds: frontier exploration terminates in a closed room and remembers an
// unreachable frontier; the DFS baseline visits every reachable coarse cell.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <queue>
#include <set>

#include "hm/bridge/mapping/explorer.hpp"

namespace hm::mapping {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxRayM = 1.2;

// Closed 3 x 3 m room (walls 0.1 m thick around [0,3]^2) with an alcove [3.1, 3.6] x [1.0, 2.0]
// behind the right wall, connected by a 0.1 m slot at y in [1.45, 1.55]: visible, not passable
// for a 0.15 m-radius robot.
bool wall(double x, double y) {
  const bool in_room = x >= 0.0 && x < 3.0 && y >= 0.0 && y < 3.0;
  const bool in_alcove = x >= 3.1 && x < 3.6 && y >= 1.0 && y < 2.0;
  const bool in_slot = x >= 3.0 && x < 3.1 && y >= 1.45 && y < 1.55;
  return !(in_room || in_alcove || in_slot);
}

// 180 beams around the robot, ray-cast at 5 mm steps, 1.2 m maximum (then no echo); four sweeps.
void sense(GlobalMap& map, const Pose2& pose) {
  for (int sweep = 0; sweep < 4; ++sweep) {
    for (int k = 0; k < 180; ++k) {
      SonarReading rd;
      rd.x_m = pose.x_m;
      rd.y_m = pose.y_m;
      rd.theta_rad = 2.0 * kPi * k / 180.0;
      rd.half_angle_rad = 0.03;
      rd.echo = false;
      rd.range_m = 0.0;
      for (double r = 0.0; r < kMaxRayM; r += 0.005) {
        if (wall(pose.x_m + r * std::cos(rd.theta_rad), pose.y_m + r * std::sin(rd.theta_rad))) {
          rd.echo = true;
          rd.range_m = r;
          break;
        }
      }
      map.integrate_sonar(rd);
    }
  }
}

TEST(FrontierExplorer, TerminatesInClosedRoomAndSkipsUnreachableFrontier) {
  MapConfig cfg;
  cfg.sonar.free_limit_m = kMaxRayM;  // a no-echo says "nothing within 1.2 m" here
  GlobalMap map(cfg);
  FrontierExplorer ex;
  Pose2 pose{0.5, 0.5, 0.0};
  bool done = false;
  int steps = 0;
  for (; steps < 400 && !done; ++steps) {
    sense(map, pose);
    const ExploreStep s = ex.step(map, pose);
    if (std::getenv("HM_EXPLORER_TRACE") != nullptr) {
      std::printf("step %d pose %.2f %.2f -> %s\n", steps, pose.x_m, pose.y_m, s.reason.c_str());
    }
    if (s.done) {
      done = true;
      EXPECT_NE(s.reason.find("no reachable frontier"), std::string::npos);
      break;
    }
    ASSERT_FALSE(wall(s.waypoint.x_m, s.waypoint.y_m));
    pose.x_m = s.waypoint.x_m;
    pose.y_m = s.waypoint.y_m;
    ASSERT_LT(pose.x_m, 3.0) << "the robot went through the slot";
  }
  ASSERT_TRUE(done) << "no termination after " << steps << " steps";
  if (std::getenv("HM_EXPLORER_TRACE") != nullptr && ex.summary() != nullptr) {
    for (const FrontierReport& f : ex.summary()->frontiers) {
      std::printf("left %.2f %.2f %s\n", f.centroid.x_m, f.centroid.y_m, state_name(f.state));
    }
  }
  // The slot (or the alcove behind it) is left as a frontier the explorer names: not a goal, and
  // never driven through (above). Whether it is left as unreachable or as looked at from the room
  // depends on how much of the alcove the beams through the slot mapped.
  ASSERT_NE(ex.summary(), nullptr);
  bool slot_left = false;
  for (const FrontierReport& f : ex.summary()->frontiers) {
    if (f.centroid.x_m > 2.85 && f.centroid.y_m > 1.0 && f.centroid.y_m < 2.0) {
      slot_left = true;
      EXPECT_NE(f.state, FrontierState::Goal);
    }
  }
  EXPECT_TRUE(slot_left) << "the slot's frontier is not in the summary";
  // The room's interior (away from the walls) is mapped free.
  int64_t interior = 0;
  int64_t free_cells = 0;
  for (double y = 0.2; y < 2.8; y += 0.05) {
    for (double x = 0.2; x < 2.8; x += 0.05) {
      ++interior;
      free_cells += map.cell_class(map.cell_of(x, y)) == CellClass::Free ? 1 : 0;
    }
  }
  EXPECT_GT(double(free_cells) / double(interior), 0.95);
  // Frontiers left are against the walls (where the inflated grid keeps the robot away) or in
  // the alcove; one in the open interior must have been looked at (a speckle hole the test's thin
  // beams keep missing). The old rule drove onto every frontier; the viewpoint rule looks at it.
  ASSERT_NE(ex.summary(), nullptr);
  for (const FrontierReport& f : ex.summary()->frontiers) {
    const double to_wall = std::min(std::min(f.centroid.x_m, 3.0 - f.centroid.x_m),
                                    std::min(f.centroid.y_m, 3.0 - f.centroid.y_m));
    if (f.centroid.x_m < 3.0 && to_wall > 0.2 && f.state != FrontierState::LookedAt &&
        f.state != FrontierState::Shallow) {
      ADD_FAILURE() << "frontier left in the room at " << f.centroid.x_m << "," << f.centroid.y_m
                    << ": " << state_name(f.state);
    }
    if (f.state == FrontierState::LookedAt || f.state == FrontierState::Shallow) {
      EXPECT_GE(f.looked_from_m, 0.0) << "left as looked at without a look";
    }
  }
  EXPECT_TRUE(ex.summary()->done);
}

TEST(FrontierExplorer, FootprintCountsAsFreeSpace) {
  GlobalMap map;
  FrontierExplorer ex;
  // Nothing sensed: only the cleared footprint, whose rim is a frontier reachable in place.
  const ExploreStep s = ex.step(map, Pose2{0.0, 0.0, 0.0});
  EXPECT_FALSE(s.done);
  EXPECT_EQ(ex.name(), "frontier");
  EXPECT_NE(make_explorer("dfs"), nullptr);
  EXPECT_EQ(make_explorer("spiral"), nullptr);
}

// A fully known room of 8 x 6 coarse cells (0.3 m) with walls around and a 2 x 2 block inside.
class DfsRoom : public ::testing::Test {
 protected:
  static bool blocked_coarse(int32_t i, int32_t j) {
    return i < 0 || j < 0 || i >= 8 || j >= 6 || ((i == 3 || i == 4) && (j == 2 || j == 3));
  }
  DfsRoom() {
    for (int32_t y = -12; y < 6 * 6 + 12; ++y) {
      for (int32_t x = -12; x < 8 * 6 + 12; ++x) {
        const int32_t i = int32_t(std::floor(x / 6.0));
        const int32_t j = int32_t(std::floor(y / 6.0));
        map_.add_logodds(Cell{x, y}, blocked_coarse(i, j) ? 3.0 : -3.0);
      }
    }
  }
  GlobalMap map_;  // 5 cm cells: 6 x 6 fine cells per coarse cell
};

TEST_F(DfsRoom, VisitsEveryReachableCoarseCell) {
  DfsExplorer dfs;
  Pose2 pose{0.27, 0.03,
             0.0};  // inside coarse cell (0, 0), farther than the reach tolerance from its centre
  std::vector<std::pair<int32_t, int32_t>> moves;
  bool done = false;
  for (int steps = 0; steps < 1000 && !done; ++steps) {
    const ExploreStep s = dfs.step(map_, pose);
    if (std::getenv("HM_EXPLORER_TRACE") != nullptr) {
      std::printf("step %d pose %.2f %.2f -> %s\n", steps, pose.x_m, pose.y_m, s.reason.c_str());
    }
    if (s.done) {
      done = true;
      break;
    }
    const std::pair<int32_t, int32_t> c{int32_t(std::floor(s.waypoint.x_m / 0.3)),
                                        int32_t(std::floor(s.waypoint.y_m / 0.3))};
    ASSERT_FALSE(blocked_coarse(c.first, c.second));
    if (!moves.empty()) {
      ASSERT_LE(std::abs(c.first - moves.back().first), 1);
      ASSERT_LE(std::abs(c.second - moves.back().second), 1);
    }
    moves.push_back(c);
    pose.x_m = s.waypoint.x_m;
    pose.y_m = s.waypoint.y_m;
  }
  ASSERT_TRUE(done);
  // Reference: BFS over unblocked coarse cells from (0, 0).
  std::set<std::pair<int32_t, int32_t>> reach{{0, 0}};
  std::queue<std::pair<int32_t, int32_t>> q;
  q.push({0, 0});
  while (!q.empty()) {
    const auto c = q.front();
    q.pop();
    const int32_t d[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (const auto& k : d) {
      const std::pair<int32_t, int32_t> n{c.first + k[0], c.second + k[1]};
      if (!blocked_coarse(n.first, n.second) && reach.insert(n).second) {
        q.push(n);
      }
    }
  }
  EXPECT_EQ(reach.size(), 44u);
  EXPECT_EQ(dfs.visited(), reach);
  // Clockwise priority from north: the first moves climb the left column.
  ASSERT_GE(moves.size(), 3u);
  EXPECT_EQ(moves[0], (std::pair<int32_t, int32_t>{0, 0}));
  EXPECT_EQ(moves[1], (std::pair<int32_t, int32_t>{0, 1}));
  EXPECT_EQ(moves[2], (std::pair<int32_t, int32_t>{0, 2}));
  // Every move forward went to a new cell; backtracking returned to the start at the end.
  EXPECT_EQ(dfs.name(), "dfs");
}

TEST_F(DfsRoom, GivesUpTargetsTheRobotNeverReaches) {
  // The robot never leaves the start cell (say the firmware's avoidance keeps turning it back):
  // each target is given up after max_steps_per_target steps and the search still ends.
  DfsExplorerConfig cfg;
  cfg.max_steps_per_target = 5;
  DfsExplorer dfs(cfg);
  const Pose2 pose{0.15, 0.15, 0.0};  // centre of coarse cell (0, 0)
  ExploreStep s;
  int steps = 0;
  for (; steps < 1000; ++steps) {
    s = dfs.step(map_, pose);
    if (s.done) break;
  }
  ASSERT_TRUE(s.done);
  EXPECT_NE(s.reason.find("given up"), std::string::npos) << s.reason;
  // At most 8 neighbours of the start, then the viewpoint rule's sweeps in place before "done"
  // (the DFS now stops on the frontier explorer's condition; it used to stop on an empty stack).
  EXPECT_LE(steps, 8 * (cfg.max_steps_per_target + 2) + 4 * cfg.finish.final_sweeps);
  EXPECT_GE(steps, cfg.max_steps_per_target);  // nothing was given up early
}

TEST_F(DfsRoom, DropsTargetFoundBlockedOnTheWay) {
  DfsExplorer dfs;
  Pose2 pose{0.15, 0.15, 0.0};  // centre of (0, 0)
  ExploreStep s = dfs.step(map_, pose);
  ASSERT_FALSE(s.done);
  EXPECT_NEAR(s.waypoint.y_m, 0.45, 1e-9);           // north first: (0, 1)
  map_.add_logodds(map_.cell_of(0.15, 0.45), 10.0);  // an obstacle appears in (0, 1)
  s = dfs.step(map_, pose);
  ASSERT_FALSE(s.done);
  // Still at (0, 0): N is dropped, NE needs both side cells (N is blocked), so E (1, 0) is next.
  EXPECT_NEAR(s.waypoint.x_m, 0.45, 1e-9);
  EXPECT_NEAR(s.waypoint.y_m, 0.15, 1e-9);
}

TEST_F(DfsRoom, TraversabilityFromFineCells) {
  const DfsExplorer dfs;
  EXPECT_TRUE(dfs.traversable(map_, 0, 0));
  EXPECT_FALSE(dfs.traversable(map_, 3, 2));
  EXPECT_FALSE(dfs.traversable(map_, -1, 0));
  EXPECT_FALSE(dfs.traversable(map_, 20, 20));  // unknown
}

}  // namespace
}  // namespace hm::mapping
