// The frontier explorer's visits, probes and trodden doors (explorer.cpp's notes): a corridor the
// sonar cannot see down is driven into, a door whose gap the map holds as unknown is tried, and a
// door the robot came through stays open when the sonar later smears its jambs shut.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "hm/bridge/mapping/explorer.hpp"
#include "hm/bridge/mapping/global_map.hpp"
#include "painted_map.hpp"

namespace hm::mapping {
namespace {

constexpr double kCellM = 0.05;  // GlobalMap's default resolution

// One no-echo reading pointing back into known free space: the ring is alive, and the map's
// classes do not change.
void ring_alive(GlobalMap& map, const Pose2& p) {
  SonarReading r;
  r.x_m = p.x_m;
  r.y_m = p.y_m;
  r.theta_rad = p.theta_rad + 3.14159265;
  r.echo = false;
  r.half_angle_rad = 0.26;
  map.integrate_sonar(r);
}

// What driving from a to b down the corridor does to the map: the footprint and the side sonars,
// which meet the corridor walls head-on, clear its cross-section (the explorer itself clears only
// where the robot stands at each step).
void drive(GlobalMap& map, const Point2& a, const Point2& b) {
  const int32_t x0 = int32_t(std::floor((std::min(a.x_m, b.x_m) - 0.1) / kCellM));
  const int32_t x1 = int32_t(std::floor((std::max(a.x_m, b.x_m) + 0.1) / kCellM));
  for (int32_t cx = x0; cx <= x1; ++cx) {
    for (int32_t cy = 0; cy < int32_t(1.2 / kCellM + 0.5); ++cy) {
      const Cell c{cx, cy};
      if (map.cell_class(c) != CellClass::Occupied) {
        map.add_logodds(c, map.config().logodds_min - map.logodds(c));
      }
    }
  }
}

// A 1.2 m wide corridor along x, closed at x = 0, known free up to x = 2 and unknown beyond
// (longer than the sonar's range: nothing down it echoes, so a look leaves it unknown).
GlobalMap long_corridor() {
  return test::painted_map(-0.2, -0.2, 8.0, 1.4, [](double x, double y) {
    if (x < 0.0 || y < 0.0 || y >= 1.2) return CellClass::Occupied;
    return x < 2.0 ? CellClass::Free : CellClass::Unknown;
  });
}

TEST(FrontierVisits, ACorridorTheSonarCannotSeeDownIsDrivenInto) {
  GlobalMap map = long_corridor();
  ring_alive(map, Pose2{1.0, 0.6, 0.0});
  FrontierExplorer ex;
  Pose2 pose{1.75, 0.6, 0.0};
  bool stood = false;
  for (int step = 0; step < 80 && pose.x_m < 4.0; ++step) {
    const ExploreStep s = ex.step(map, pose);
    ASSERT_FALSE(s.done) << "done at x = " << pose.x_m << ": " << s.reason;
    if (s.reason.find("standing on") != std::string::npos) {
      stood = true;
      // Driven through the frontier cell into the unknown beyond it, not stopped on it.
      const Point2& end = s.waypoints.back();
      EXPECT_EQ(map.cell_class(map.cell_of(end.x_m, end.y_m)), CellClass::Unknown)
          << s.reason << ", from x = " << pose.x_m << " to " << end.x_m;
      EXPECT_GT(end.x_m, pose.x_m) << s.reason;
    }
    const Point2 to = s.waypoints.back();
    drive(map, Point2{pose.x_m, pose.y_m}, to);
    pose = Pose2{to.x_m, to.y_m, std::atan2(to.y_m - pose.y_m, to.x_m - pose.x_m)};
  }
  EXPECT_TRUE(stood);
  EXPECT_GE(pose.x_m, 4.0) << "crept only to " << pose.x_m;
  EXPECT_GT(ex.summary()->visits, 0u);
}

TEST(FrontierVisits, NoVisitWithoutASonarReading) {
  // The same corridor with a silent ring: the frontier was in the cones' geometry but nothing was
  // looked at, so the explorer does not creep blind; it finishes with the frontier named.
  GlobalMap map = long_corridor();
  FrontierExplorer ex;
  Pose2 pose{1.75, 0.6, 0.0};
  ExploreStep s;
  for (int step = 0; step < 200 && !s.done; ++step) {
    s = ex.step(map, pose);
    EXPECT_EQ(s.reason.find("standing on"), std::string::npos) << s.reason;
    for (const Point2& w : s.waypoints) EXPECT_LT(w.x_m, 2.0) << s.reason;
    if (s.done) break;
    pose = Pose2{s.waypoints.back().x_m, s.waypoints.back().y_m,
                 s.has_final_heading ? s.final_heading_rad : pose.theta_rad};
  }
  EXPECT_TRUE(s.done) << s.reason;
  EXPECT_EQ(ex.summary()->visits, 0u);
}

// Room A (y in [0, 2)) and room B (y in [2.1, 2.9), x in [0.5, 3.5)) known free, unknown beyond,
// the wall between them at y in [2.0, 2.1) with a gap of door_m centred on x = 2 that the map
// holds as unknown (the sonar looked through it, and its cone never resolved the jambs).
// phantom_cells Occupied cells side by side (along x, from x = 1.95) sit in the middle of the gap.
GlobalMap unknown_door(double door_m, int phantom_cells) {
  return test::painted_map(-0.2, -0.2, 4.2, 3.8, [door_m, phantom_cells](double x, double y) {
    if (x < 0.0 || x >= 4.0 || y < 0.0) return CellClass::Occupied;
    if (y < 2.0) return CellClass::Free;
    if (y < 2.1) {
      if (x >= 2.0 - kCellM && x < 2.0 + (phantom_cells - 1) * kCellM) return CellClass::Occupied;
      return std::abs(x - 2.0) < door_m / 2 ? CellClass::Unknown : CellClass::Occupied;
    }
    return x >= 0.5 && x < 3.5 && y < 2.9 ? CellClass::Free : CellClass::Unknown;
  });
}

// The explorer stepped from (2.0, 0.6) facing the door at y = 2.0, the robot put on each plan's
// last waypoint, until a waypoint lies past the door (y > 2.1), it reports done, or 200 plans.
struct DoorRun {
  bool probed = false;   ///< some plan was a probe
  bool crossed = false;  ///< some waypoint lay past the door
  std::string reason;    ///< the last plan's reason
};

DoorRun explore_towards_the_door(GlobalMap& map) {
  FrontierExplorer ex;
  Pose2 pose{2.0, 0.6, 1.5708};
  DoorRun r;
  for (int step = 0; step < 200 && !r.crossed; ++step) {
    const ExploreStep s = ex.step(map, pose);
    r.reason = s.reason;
    if (s.done) break;
    r.probed = r.probed || s.reason.find("probing") != std::string::npos;
    for (const Point2& w : s.waypoints) r.crossed = r.crossed || w.y_m > 2.1;
    pose = Pose2{s.waypoints.back().x_m, s.waypoints.back().y_m,
                 s.has_final_heading ? s.final_heading_rad : pose.theta_rad};
  }
  return r;
}

struct ProbeCase {
  double door_m;
  int phantom_cells;
  bool probes;
};

class ProbeTest : public ::testing::TestWithParam<ProbeCase> {};

TEST_P(ProbeTest, ADoorSeenButNotMappedIsTriedWhenTheRobotFits) {
  const ProbeCase c = GetParam();
  GlobalMap map = unknown_door(c.door_m, c.phantom_cells);
  const DoorRun r = explore_towards_the_door(map);
  EXPECT_EQ(r.probed, c.probes) << r.reason;
  EXPECT_EQ(r.crossed, c.probes) << r.reason;
}

INSTANTIATE_TEST_SUITE_P(
    Doors, ProbeTest,
    ::testing::Values(ProbeCase{0.6, 0, true},    // a door, unresolved
                      ProbeCase{0.25, 0, false},  // painted 4 cells (0.2 m): no chord at its
                                                  // jambs holds the robot's 0.2 m
                      ProbeCase{0.15, 0, false},  // narrower than the robot
                      ProbeCase{0.6, 1, true},    // one lone phantom cell in the gap
                      ProbeCase{0.6, 2, true}),   // two side by side: 0.25 m left each side,
                                                  // the robot's 0.2 m fits
    [](const ::testing::TestParamInfo<ProbeCase>& i) {
      return "door_" + std::to_string(int(i.param.door_m * 100)) + "cm_" +
             std::to_string(i.param.phantom_cells) + "_phantom";
    });

TEST(FrontierVisits, ADoorTheRobotCameThroughStaysOpenWhenItsJambsAreSmearedShut) {
  // Room A's floor strip y in [0.3, 0.6) is unknown: a frontier behind the robot once it is in B.
  GlobalMap map = test::painted_map(-0.2, -0.2, 4.2, 3.8, [](double x, double y) {
    if (x < 0.0 || x >= 4.0 || y < 0.0 || y >= 3.6) return CellClass::Occupied;
    if (y < 0.6 && x < 1.0) return CellClass::Unknown;
    if (y >= 2.0 && y < 2.1) return std::abs(x - 2.0) < 0.3 ? CellClass::Free : CellClass::Occupied;
    return CellClass::Free;
  });
  ring_alive(map, Pose2{2.0, 1.0, 1.5708});
  FrontierExplorer ex;
  for (double y = 1.0; y <= 3.0 + 1e-9; y += 0.1) ex.step(map, Pose2{2.0, y, 1.5708});
  // The sonar now maps the whole door gap occupied (a cone's smear from both jambs).
  for (int32_t cx = int32_t(std::floor(1.7 / kCellM)); cx < int32_t(std::ceil(2.3 / kCellM));
       ++cx) {
    for (int32_t cy = int32_t(std::floor(2.0 / kCellM)); cy < int32_t(std::ceil(2.1 / kCellM));
         ++cy) {
      map.add_logodds(Cell{cx, cy}, 6.0);
    }
  }
  const ExploreStep s = ex.step(map, Pose2{2.0, 3.0, -1.5708});
  ASSERT_FALSE(s.done) << s.reason;
  bool back_through = false;
  for (const Point2& w : s.waypoints) back_through = back_through || w.y_m < 2.0;
  EXPECT_TRUE(back_through) << s.reason;
  EXPECT_EQ(s.reason.find("probing"), std::string::npos) << s.reason;
}

// Room A (y in [0, 2)) and a deep room B (y in [2.1, 4.0), x in [0.5, 3.5)) behind a 0.4 m door
// at x = 2 with a lone phantom cell in it, which closes the inflated grid even at the narrow
// margin. Room B was seen through the door from afar: free, with its far end unknown, more than
// the view range from anywhere the robot can reach.
GlobalMap far_room_behind_a_door() {
  return test::painted_map(-0.2, -0.2, 4.2, 4.6, [](double x, double y) {
    if (x < 0.0 || x >= 4.0 || y < 0.0 || y >= 4.4) return CellClass::Occupied;
    if (y < 2.0) return CellClass::Free;
    if (y < 2.1) {
      if (x >= 1.95 && x < 2.0 && y < 2.05) return CellClass::Occupied;  // the phantom
      return x >= 1.8 && x < 2.2 ? CellClass::Free : CellClass::Occupied;
    }
    if (x < 0.5 || x >= 3.5) return CellClass::Occupied;
    return y < 4.0 ? CellClass::Free : CellClass::Unknown;
  });
}

TEST(FrontierVisits, ARoomSeenThroughADoorFromAfarIsReachedThroughIt) {
  GlobalMap map = far_room_behind_a_door();
  ring_alive(map, Pose2{2.0, 0.6, -1.5708});
  const DoorRun r = explore_towards_the_door(map);
  EXPECT_TRUE(r.probed) << r.reason;
  EXPECT_TRUE(r.crossed) << r.reason;
}

}  // namespace
}  // namespace hm::mapping
