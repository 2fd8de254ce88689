// The frontier explorer's rules on hand-made maps (issue 15): a viewpoint behind a 0.6 m door,
// a frontier seen through a one-cell leak, "done" only without reachable viewpoints, recovery
// after no progress, hysteresis between two nearly equal goals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>

#include "hm/bridge/mapping/explorer.hpp"
#include "painted_map.hpp"

namespace hm::mapping {
namespace {

constexpr double kRes = 0.05;

bool in(double v, double lo, double hi) {
  return v >= lo && v < hi;
}

const FrontierReport* report_near(const ExplorationSummary& s, double x, double y, double r) {
  for (const FrontierReport& f : s.frontiers) {
    if (std::hypot(f.centroid.x_m - x, f.centroid.y_m - y) < r) return &f;
  }
  return nullptr;
}

void trace(int step, const Pose2& p, const ExploreStep& s) {
  if (std::getenv("HM_EXPLORER_TRACE") != nullptr) {
    std::printf("step %d pose %.2f %.2f -> %s\n", step, p.x_m, p.y_m, s.reason.c_str());
  }
}

// Room A y in [0, 2), a wall y in [2.0, 2.1) with a door of door_m centred on x = 2, room B
// known free for y in [2.1, 3.6) (x in [0.5, 3.5)), unknown beyond: B's frontier is 1.5 m past
// the door, out of view range from room A.
struct DoorCase {
  double door_m;
  bool through;  // the plan goes through the door
};

class DoorTest : public ::testing::TestWithParam<DoorCase> {};

TEST_P(DoorTest, ViewpointBehindDoor) {
  const DoorCase c = GetParam();
  GlobalMap map = test::painted_map(-0.2, -0.2, 4.2, 3.6, [&](double x, double y) {
    if (x < 0.0 || x >= 4.0 || y < 0.0) return CellClass::Occupied;
    if (y < 2.0) return CellClass::Free;
    if (y < 2.1) return std::abs(x - 2.0) < c.door_m / 2 ? CellClass::Free : CellClass::Occupied;
    return in(x, 0.5, 3.5) ? CellClass::Free : CellClass::Unknown;
  });
  FrontierExplorer ex;
  const Pose2 pose{2.0, 0.5, 1.5708};
  const ExploreStep s = ex.step(map, pose);
  trace(0, pose, s);
  ASSERT_FALSE(s.done) << s.reason;
  bool crosses = false;
  for (const Point2& w : s.waypoints) crosses = crosses || w.y_m > 2.1;
  EXPECT_EQ(crosses, c.through) << s.reason;
  const FrontierReport* b = report_near(*ex.summary(), 2.0, 3.55, 1.0);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->state, c.through ? FrontierState::Goal : FrontierState::Blocked)
      << state_name(b->state);
  if (c.through) {
    // The path enters room B through the opening, well clear of the jambs.
    for (size_t i = 1; i < s.waypoints.size(); ++i) {
      const Point2& a = s.waypoints[i - 1];
      const Point2& q = s.waypoints[i];
      if ((a.y_m - 2.05) * (q.y_m - 2.05) < 0.0) {
        const double x = a.x_m + (q.x_m - a.x_m) * (2.05 - a.y_m) / (q.y_m - a.y_m);
        EXPECT_LT(std::abs(x - 2.0), c.door_m / 2 - 0.1);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Mapping, DoorTest,
                         ::testing::Values(DoorCase{0.6, true}, DoorCase{0.5, true},
                                           DoorCase{0.3, true}, DoorCase{0.2, false}),
                         [](const ::testing::TestParamInfo<DoorCase>& i) {
                           return "door_" + std::to_string(int(std::lround(i.param.door_m * 100))) +
                                  "cm";
                         });

// A closed, fully known room [0, 3) x [0, 2) whose top wall has a one-cell leak at x = 1.5; behind
// it a little fan of free cells (as a stray beam leaves it) with unknown beyond.
GlobalMap leak_room() {
  return test::painted_map(-0.2, -0.2, 3.2, 3.0, [](double x, double y) {
    if (x < 0.0 || x >= 3.0 || y < 0.0) return CellClass::Occupied;
    if (y < 2.0) return CellClass::Free;
    if (y < 2.1) return in(x, 1.5, 1.55) ? CellClass::Free : CellClass::Occupied;
    return (y < 2.5 && std::abs(x - 1.525) < (y - 2.0) * 0.6 + 0.05) ? CellClass::Free
                                                                     : CellClass::Unknown;
  });
}

TEST(FrontierExplorer, LeakedFrontierIsNoGoalButIsApproachedBeforeDone) {
  GlobalMap map = leak_room();
  FrontierExplorer ex;
  Pose2 pose{0.5, 0.5, 0.0};
  bool approached = false;
  ExploreStep s;
  int steps = 0;
  for (; steps < 60; ++steps) {
    s = ex.step(map, pose);
    trace(steps, pose, s);
    if (const FrontierReport* f = report_near(*ex.summary(), 1.525, 2.4, 0.4)) {
      ASSERT_NE(f->state, FrontierState::Goal) << "a viewpoint through a one-cell leak";
      ASSERT_NE(f->state, FrontierState::Reachable);
    }
    if (s.done) break;
    for (const Point2& w : s.waypoints)
      ASSERT_LT(w.y_m, 2.0) << "planned through the leak: " << s.reason;
    if (s.reason.find("approaching") != std::string::npos) {
      approached = true;
      EXPECT_GT(s.waypoints.back().y_m, 1.3);  // the nearest reachable place, under the leak
    }
    pose = Pose2{s.waypoints.back().x_m, s.waypoints.back().y_m, pose.theta_rad};  // drive there
    if (s.has_final_heading) pose.theta_rad = s.final_heading_rad;
  }
  ASSERT_TRUE(s.done) << s.reason;
  EXPECT_TRUE(approached) << "done before the leaked frontier was looked at from nearby";
  const FrontierReport* f = report_near(*ex.summary(), 1.525, 2.4, 0.4);
  ASSERT_NE(f, nullptr);
  EXPECT_TRUE(f->state == FrontierState::Blocked || f->state == FrontierState::NoViewpoint)
      << state_name(f->state);
  EXPECT_TRUE(f->approached);
  EXPECT_NE(s.reason.find("no reachable frontier"), std::string::npos);
}

// A corridor [0, 8) x [0, 0.8) known free over [x_known0, x_known1), unknown beyond both ends.
GlobalMap corridor(double x_known0, double x_known1) {
  return test::painted_map(-0.2, -0.2, 8.2, 1.0, [&](double x, double y) {
    if (y < 0.0 || y >= 0.8) return CellClass::Occupied;
    return in(x, x_known0, x_known1) ? CellClass::Free : CellClass::Unknown;
  });
}

TEST(FrontierExplorer, DoneOnlyWhenNoFrontierHasAReachableViewpoint) {
  // The robot never moves (its wheels slip): the far frontier keeps a reachable viewpoint, so the
  // explorer recovers and finally gives the frontier up instead of saying "done" early.
  GlobalMap map = corridor(0.0, 5.0);
  FrontierExplorer ex;
  const Pose2 pose{0.4, 0.4, 0.0};
  ExploreStep s;
  int steps = 0;
  for (; steps < 300; ++steps) {
    s = ex.step(map, pose);
    trace(steps, pose, s);
    const ExplorationSummary& sum = *ex.summary();
    bool reachable = false;
    for (const FrontierReport& f : sum.frontiers) {
      reachable = reachable || f.state == FrontierState::Goal ||
                  f.state == FrontierState::Reachable || f.state == FrontierState::Unevaluated;
    }
    if (s.done) {
      EXPECT_FALSE(reachable) << "done with a reachable viewpoint left";
      break;
    }
  }
  ASSERT_TRUE(s.done);
  FrontierExplorerConfig cfg;
  EXPECT_GE(ex.summary()->goals_given_up, cfg.max_tries);
  EXPECT_GE(ex.summary()->sweeps, 1u);
  EXPECT_GT(steps, 2 * cfg.max_tries * cfg.stall_plans);  // not given up early
  const FrontierReport* f = report_near(*ex.summary(), 5.0, 0.4, 0.5);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->state, FrontierState::GivenUp);
  EXPECT_NE(s.reason.find("given_up"), std::string::npos) << s.reason;
}

TEST(FrontierExplorer, RecoveryAfterNoProgress) {
  GlobalMap map = corridor(0.0, 5.0);
  FrontierExplorerConfig cfg;
  FrontierExplorer ex(cfg);
  Pose2 pose{0.4, 0.4, 0.0};
  // A few plans driving, so that there is a trail to back off along; then stuck.
  for (int i = 0; i < 4; ++i) {
    ex.step(map, pose);
    pose.x_m += 0.15;
  }
  int first_sweep = -1;
  int first_back_off = -1;
  for (int i = 0; i < 3 * cfg.stall_plans && first_back_off < 0; ++i) {
    const ExploreStep s = ex.step(map, pose);
    trace(i, pose, s);
    ASSERT_FALSE(s.done);
    if (first_sweep < 0 && s.reason.find("sweeping") != std::string::npos) {
      first_sweep = i;
      EXPECT_TRUE(s.has_final_heading);
      EXPECT_NEAR(s.waypoint.x_m, pose.x_m, 1e-9);  // a turn in place
      EXPECT_GT(std::abs(geo::wrap_rad(s.final_heading_rad - pose.theta_rad)), 1.0);
    }
    if (s.reason.find("backing off") != std::string::npos) {
      first_back_off = i;
      EXPECT_LT(s.waypoint.x_m, pose.x_m - 0.25);  // back along the way it came
    }
  }
  EXPECT_GE(first_sweep, cfg.stall_plans - 1);
  EXPECT_LE(first_sweep, cfg.stall_plans + 1);
  EXPECT_GT(first_back_off, first_sweep);
  EXPECT_EQ(ex.summary()->sweeps, 1u);
  EXPECT_EQ(ex.summary()->back_offs, 1u);
}

struct HysteresisCase {
  double offset_m;  // robot moved this far towards the right-hand frontier
  bool switches;
};

class HysteresisTest : public ::testing::TestWithParam<HysteresisCase> {};

TEST_P(HysteresisTest, KeepsTheGoalWhenTwoAreNearlyEqual) {
  // Known free x in [1, 7): frontiers at both ends, 3 m from the middle (never in look range).
  GlobalMap map = corridor(1.0, 7.0);
  FrontierExplorer ex;
  const Pose2 mid{4.0, 0.4, 1.5708};  // facing the wall: both turns cost the same
  const ExploreStep first = ex.step(map, mid);
  ASSERT_FALSE(first.done);
  const bool left = first.waypoints.back().x_m < 4.0;
  const double towards_other = left ? 1.0 : -1.0;
  const Pose2 moved{4.0 + towards_other * GetParam().offset_m, 0.4, 1.5708};
  const ExploreStep next = ex.step(map, moved);
  ASSERT_FALSE(next.done);
  const bool now_left = next.waypoints.back().x_m < moved.x_m;
  EXPECT_EQ(now_left != left, GetParam().switches) << next.reason;
}

INSTANTIATE_TEST_SUITE_P(Mapping, HysteresisTest,
                         ::testing::Values(HysteresisCase{0.05, false}, HysteresisCase{0.15, false},
                                           HysteresisCase{0.6, true}),
                         [](const ::testing::TestParamInfo<HysteresisCase>& i) {
                           return "moved_" +
                                  std::to_string(int(std::lround(i.param.offset_m * 100))) + "cm";
                         });

TEST(ExplorationSummary, JsonNamesTheFrontiersLeftAndWhy) {
  GlobalMap map = leak_room();
  FrontierExplorer ex;
  ex.step(map, Pose2{0.5, 0.5, 0.0});
  const nlohmann::ordered_json j = summary_json(*ex.summary());
  EXPECT_EQ(j["plans"], 1);
  ASSERT_TRUE(j["frontiers"].is_array());
  ASSERT_FALSE(j["frontiers"].empty());
  int counted = 0;
  for (auto it = j["left"].begin(); it != j["left"].end(); ++it) counted += it.value().get<int>();
  EXPECT_EQ(counted, int(j["frontiers"].size()));
  EXPECT_TRUE(j["frontiers"][0].contains("state"));
}

}  // namespace
}  // namespace hm::mapping
