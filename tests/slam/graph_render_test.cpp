// The pose graph against a loop with a known drift, and the keyframe re-render against a map
// drawn directly at the corrected poses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "hm/bridge/slam/keyframe_map.hpp"
#include "hm/bridge/slam/pose_graph.hpp"
#include "slam_test_util.hpp"

namespace hm::slam {
namespace {

using geo::Pose2;

/// A 4 x 4 m square driven as n_per_side steps per side (turning 90 degrees at each corner).
std::vector<Pose2> square_loop(int n_per_side) {
  std::vector<Pose2> p;
  Pose2 cur{0.0, 0.0, 0.0};
  const double step = 4.0 / n_per_side;
  for (int side = 0; side < 4; ++side) {
    for (int k = 0; k < n_per_side; ++k) {
      p.push_back(cur);
      cur = geo::compose(cur, Pose2{step, 0.0, k == n_per_side - 1 ? geo::kPi / 2.0 : 0.0});
    }
  }
  p.push_back(cur);  // back at the start
  return p;
}

TEST(PoseGraph, LoopClosureRemovesAKnownHeadingDrift) {
  const std::vector<Pose2> truth = square_loop(10);
  const double drift_rad = 0.008;  // per step: a gyro bias the odometry does not see
  PoseGraph g;
  Pose2 est = truth[0];
  g.add_node(est);
  Eigen::Matrix3d odo = Eigen::Matrix3d::Zero();
  odo.diagonal() << 4e-4, 4e-4, 1e-4;
  double max_before = 0.0;
  for (size_t i = 1; i < truth.size(); ++i) {
    Pose2 rel = geo::relative(truth[i - 1], truth[i]);
    rel.theta_rad += drift_rad;
    est = geo::compose(est, rel);
    max_before = std::max(max_before, geo::distance_m(est, truth[i]));
    g.add_node(est);
    ASSERT_TRUE(g.add_edge(uint32_t(i - 1), uint32_t(i), rel, odo, false));
  }
  const uint32_t last = uint32_t(truth.size() - 1);
  const double end_before = geo::distance_m(g.pose(last), truth[last]);
  ASSERT_GT(end_before, 0.5);
  // The robot recognises the start: a match of the last keyframe against the first.
  Eigen::Matrix3d loop = Eigen::Matrix3d::Zero();
  loop.diagonal() << 1e-4, 1e-4, 3e-5;
  ASSERT_TRUE(g.add_edge(0, last, geo::relative(truth[0], truth[last]), loop, true));
  EXPECT_FALSE(g.add_edge(0, 99, Pose2{}, loop, false));  // unknown node
  EXPECT_FALSE(g.add_edge(0, 1, Pose2{}, -loop, false));  // not positive definite
  const double cost_before = g.cost();
  const GraphSolveResult r = g.optimize(0);
  ASSERT_TRUE(r.ok);
  EXPECT_LT(r.final_cost, 0.05 * r.initial_cost);
  EXPECT_LT(g.cost(),
            0.05 * cost_before);  // cost() leaves the Huber loss out: the loop edge counts in full
  double max_after = 0.0;
  for (uint32_t i = 0; i <= last; ++i)
    max_after = std::max(max_after, geo::distance_m(g.pose(i), truth[i]));
  EXPECT_LT(geo::distance_m(g.pose(last), truth[last]), 0.05);
  EXPECT_LT(max_after, 0.3 * max_before) << "before " << max_before << " after " << max_after;
  EXPECT_EQ(g.pose(0).x_m, truth[0].x_m);  // the fixed node stays
}

TEST(PoseGraph, ARobustEdgeBendsTheGraphLessThanAPlainOne) {
  // A chain of 20 consistent odometry edges and one false closure claiming the end is at the start.
  auto solve = [](bool robust) {
    PoseGraph g;
    Eigen::Matrix3d odo = Eigen::Matrix3d::Zero();
    odo.diagonal() << 1e-4, 1e-4, 1e-5;
    g.add_node(Pose2{});
    for (uint32_t i = 1; i <= 20; ++i) {
      g.add_node(Pose2{0.25 * i, 0.0, 0.0});
      g.add_edge(i - 1, i, Pose2{0.25, 0.0, 0.0}, odo, false);
    }
    Eigen::Matrix3d loop = Eigen::Matrix3d::Zero();
    loop.diagonal() << 1e-3, 1e-3, 1e-4;
    g.add_edge(0, 20, Pose2{4.0, 0.0, 0.0}, loop, robust);  // 1 m short of the truth (5 m)
    EXPECT_TRUE(g.optimize(0).ok);
    return g.pose(20).x_m;
  };
  const double plain = solve(false), robust = solve(true);
  EXPECT_LT(plain, 4.9);
  EXPECT_GT(robust, plain + 0.2);
}

/// The log-odds of every cell of a box, row-major.
std::vector<double> layer(const mapping::GlobalMap& m, mapping::Cell lo, mapping::Cell hi) {
  std::vector<double> v;
  for (int32_t y = lo.y; y <= hi.y; ++y) {
    for (int32_t x = lo.x; x <= hi.x; ++x) v.push_back(m.logodds(mapping::Cell{x, y}));
  }
  return v;
}

TEST(KeyframeMap, RerenderAlongCorrectedPosesEqualsTheMapDrawnThere) {
  const std::vector<test::Segment> walls = test::room_walls();
  test::Noise noise(21);
  std::vector<PseudoScan> scans;
  const Pose2 starts[] = {{-1.5, -1.0, 0.3}, {-0.8, -0.5, 0.9}, {-0.2, 0.3, 0.1}, {0.5, -0.8, 2.4}};
  for (const Pose2& s : starts)
    scans.push_back(test::drive_scan(walls, s, 0.5, 0.4, 10, noise, 0.01));
  // Reference: every keyframe drawn at its true anchor.
  mapping::GlobalMap ref;
  KeyframeMap kr;
  for (const PseudoScan& s : scans) kr.add(s, s.anchor, ref);
  // Drifted: drawn at poses off by a growing error, then corrected and re-rendered.
  mapping::GlobalMap map;
  map.set_count_code(mapping::Cell{0, 0}, 7);  // the counts layer survives the re-render
  KeyframeMap km;
  for (size_t i = 0; i < scans.size(); ++i) {
    const Pose2 off =
        geo::compose(scans[i].anchor, Pose2{0.08 * double(i), -0.05 * double(i), 0.03 * double(i)});
    km.add(scans[i], off, map);
  }
  mapping::Cell lo, hi;
  ASSERT_TRUE(ref.observed_bounds(lo, hi));
  lo = mapping::Cell{lo.x - 10, lo.y - 10};
  hi = mapping::Cell{hi.x + 10, hi.y + 10};
  const std::vector<double> want = layer(ref, lo, hi);
  ASSERT_NE(layer(map, lo, hi), want);  // the drift shows
  for (uint32_t i = 0; i < km.size(); ++i) km.set_pose(i, scans[i].anchor);
  km.render_all(map);
  EXPECT_EQ(layer(map, lo, hi), want);
  EXPECT_EQ(map.count_code(mapping::Cell{0, 0}), 7);
  EXPECT_EQ(km.readings(), kr.readings());
  // Owners: a wall cell the first keyframe saw belongs to it after the re-render too.
  size_t owned = 0;
  for (int32_t y = lo.y; y <= hi.y; ++y) {
    for (int32_t x = lo.x; x <= hi.x; ++x) {
      const mapping::Cell c{x, y};
      if (kr.owner(c) != KeyframeMap::kNoOwner) {
        ++owned;
        EXPECT_EQ(km.owner(c), kr.owner(c));
      }
    }
  }
  EXPECT_GT(owned, 20u);
  // Re-rendering at unchanged poses changes nothing.
  km.render_all(map);
  EXPECT_EQ(layer(map, lo, hi), want);
}

}  // namespace
}  // namespace hm::slam
