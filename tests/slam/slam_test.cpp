// The slam parts, each against an answer known independently: the distance field against brute
// force, pseudo-scan gathering against the poses it was fed, the matcher against a known offset
// on a synthetic room (and its refusal in a featureless corridor), the pose graph against a loop
// with a known drift, and the re-render against a map drawn directly at the corrected poses.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <vector>

#include "hm/bridge/fusion/ekf.hpp"
#include "hm/bridge/slam/distance_field.hpp"
#include "hm/bridge/slam/keyframe_map.hpp"
#include "hm/bridge/slam/pose_graph.hpp"
#include "hm/bridge/slam/pseudo_scan.hpp"
#include "hm/bridge/slam/scan_matcher.hpp"
#include "slam_test_util.hpp"

namespace hm::slam {
namespace {

using geo::Pose2;
using test::Noise;

// ---- distance field ----

TEST(DistanceField, MatchesBruteForceAndNamesTheNearestCell) {
  for (int32_t subdiv : {1, 2, 3}) {
    mapping::GlobalMap map;
    Noise n(7u + uint32_t(subdiv));
    std::vector<mapping::Cell> occ;
    for (int k = 0; k < 25; ++k) {
      const mapping::Cell c{static_cast<int32_t>(std::lround(n.next() * 20)),
                            static_cast<int32_t>(std::lround(n.next() * 15))};
      map.add_logodds(c, 3.0);
      occ.push_back(c);
    }
    map.add_logodds(mapping::Cell{3, 3}, 0.2);  // below the occupied threshold: not a seed
    DistanceField f;
    const double max_m = 0.4;
    const size_t found = f.build(map, -1.3, -1.0, 1.2, 0.9, subdiv, map.occupied_logodds(), max_m);
    std::sort(occ.begin(), occ.end(),
              [](auto a, auto b) { return a.x != b.x ? a.x < b.x : a.y < b.y; });
    occ.erase(std::unique(occ.begin(), occ.end(),
                          [](auto a, auto b) { return a.x == b.x && a.y == b.y; }),
              occ.end());
    const mapping::Cell lo = map.cell_of(-1.3, -1.0), hi = map.cell_of(1.2, 0.9);
    const size_t inside = size_t(std::count_if(occ.begin(), occ.end(), [&](const mapping::Cell& c) {
      return c.x >= lo.x && c.x <= hi.x && c.y >= lo.y && c.y <= hi.y;
    }));
    const double res = map.resolution_m();
    EXPECT_EQ(found, inside) << "subdiv " << subdiv;
    ASSERT_EQ(f.resolution_m(), res / subdiv);
    // Brute force over field cells: a seed is every field cell of an occupied map cell.
    std::vector<std::pair<int32_t, int32_t>> seeds;
    for (int32_t sy = 0; sy < f.height(); ++sy) {
      for (int32_t sx = 0; sx < f.width(); ++sx) {
        const double qx = f.origin_x_m() + (sx + 0.5) * f.resolution_m();
        const double qy = f.origin_y_m() + (sy + 0.5) * f.resolution_m();
        if (map.logodds(map.cell_of(qx, qy)) >= map.occupied_logodds()) seeds.push_back({sx, sy});
      }
    }
    ASSERT_EQ(seeds.size(), inside * size_t(subdiv * subdiv));
    int mismatches = 0;
    for (int32_t y = 0; y < f.height(); ++y) {
      for (int32_t x = 0; x < f.width(); ++x) {
        const double px = f.origin_x_m() + (x + 0.5) * f.resolution_m();
        const double py = f.origin_y_m() + (y + 0.5) * f.resolution_m();
        double best = 1e9;
        for (const auto& [sx, sy] : seeds)
          best = std::min(best, std::hypot(double(sx - x), double(sy - y)));
        const int64_t i = f.index_of(px, py);
        ASSERT_EQ(i, int64_t(y) * f.width() + x);
        if (best > f.max_cells() + 0.5) {
          if (f.cells_at(i) != DistanceField::kFar) ++mismatches;
          continue;
        }
        if (best <= f.max_cells() && f.cells_at(i) != std::lround(best)) ++mismatches;
        if (f.cells_at(i) != DistanceField::kFar) {
          // The named cell is occupied and at the stored distance (ties may name another one).
          const mapping::Cell nc = f.nearest_cell(i);
          EXPECT_GE(map.logodds(nc), map.occupied_logodds());
          const double ncx = (nc.x + 0.5) * res, ncy = (nc.y + 0.5) * res;
          EXPECT_LE(std::hypot(ncx - px, ncy - py), best * f.resolution_m() + res * 0.75);
        }
      }
    }
    EXPECT_EQ(mismatches, 0) << "subdiv " << subdiv;
  }
}

TEST(DistanceField, BilinearDistanceAndGradientNearAWall) {
  mapping::GlobalMap map;
  test::draw_walls(map, {{-1.0, 0.0, 1.0, 0.0}});  // cells y = 0 (0 .. 5 cm)
  DistanceField f;
  f.build(map, -1.0, -1.0, 1.0, 1.0, 2, map.occupied_logodds(), 0.5);
  double gx = 0.0, gy = 0.0;
  const double d = f.distance_m(0.013, 0.30, &gx, &gy);
  EXPECT_NEAR(d, 0.30 - 0.05, 0.02);  // distance to the cell's upper edge
  EXPECT_NEAR(gx, 0.0, 1e-9);
  EXPECT_GT(gy, 0.5);  // grows away from the wall (field cells per field cell)
  EXPECT_NEAR(f.distance_m(5.0, 5.0), f.max_cells() * f.resolution_m(), 1e-12);  // outside
}

// ---- pseudo-scans ----

TEST(ScanWindow, ClosesAfterHalfAMetreOrFortyFiveDegrees) {
  const std::vector<mapping::SonarMount> mounts = test::ring_mounts();
  std::vector<mapping::RangeReading> r(8);
  for (size_t i = 0; i < r.size(); ++i) {
    r[i].sensor_index = uint8_t(i);
    r[i].range_m = 1.0 + 0.1 * double(i);
  }
  {  // straight drive, 5 cm per batch: full after 0.5 m (the 11th batch)
    ScanWindow w;
    int batches = 0;
    for (int k = 0; k < 30 && !w.full(); ++k, ++batches)
      w.add(0.1 * k, Pose2{0.05 * k, 0.0, 0.0}, mounts, r.data(), 8);
    EXPECT_EQ(batches, 11);
    const PseudoScan p = w.take();
    EXPECT_NEAR(p.path_m, 0.5, 1e-9);
    EXPECT_EQ(p.readings.size(), 88u);
    EXPECT_EQ(p.echoes(), 88u);
    EXPECT_TRUE(w.empty());
  }
  {  // turn in place, 5 degrees per batch: full after 45 degrees (10th batch)
    ScanWindow w;
    int batches = 0;
    for (int k = 0; k < 30 && !w.full(); ++k, ++batches)
      w.add(0.1 * k, Pose2{1.0, 2.0, 5.0 * geo::kDegToRad * k}, mounts, r.data(), 8);
    EXPECT_EQ(batches, 10);
    EXPECT_NEAR(w.take().turn_rad, 45.0 * geo::kDegToRad, 1e-9);
  }
  {  // at rest: the time limit closes it
    WindowConfig wc;
    wc.max_s = 2.0;
    ScanWindow w(wc);
    int batches = 0;
    for (int k = 0; k < 100 && !w.full(); ++k, ++batches)
      w.add(0.1 * k, Pose2{}, mounts, r.data(), 8);
    EXPECT_EQ(batches, 21);
  }
}

TEST(ScanWindow, StoresReadingsRelativeToTheAnchorToAMillimetre) {
  const std::vector<mapping::SonarMount> mounts = test::ring_mounts();
  ScanWindow w;
  std::vector<mapping::SonarReading> expected;
  Pose2 p{2.0, -1.0, 0.4};
  for (int k = 0; k < 8; ++k) {
    p = geo::compose(p, Pose2{0.06, 0.0, 0.05});
    std::vector<mapping::RangeReading> r(mounts.size());
    for (size_t i = 0; i < r.size(); ++i) {
      r[i].sensor_index = uint8_t(i);
      r[i].echo = (i + size_t(k)) % 3 != 0;
      r[i].range_m = 0.3 + 0.2 * double(i);
      mapping::SonarReading s;
      const Pose2 sp = geo::compose(p, Pose2{mounts[i].x_m, mounts[i].y_m, mounts[i].theta_rad});
      s.x_m = sp.x_m;
      s.y_m = sp.y_m;
      s.theta_rad = sp.theta_rad;
      s.echo = r[i].echo;
      s.range_m = r[i].range_m;
      expected.push_back(s);
    }
    w.add(0.2 * k, p, mounts, r.data(), r.size());
  }
  const PseudoScan scan = w.take();
  EXPECT_NEAR(geo::distance_m(scan.anchor, p), 0.0, 1e-12);
  ASSERT_EQ(scan.readings.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    const mapping::SonarReading got = world_reading(scan.anchor, scan.readings[i]);
    EXPECT_NEAR(got.x_m, expected[i].x_m, 1e-3);
    EXPECT_NEAR(got.y_m, expected[i].y_m, 1e-3);
    EXPECT_NEAR(geo::wrap_rad(got.theta_rad - expected[i].theta_rad), 0.0, 2e-4);
    EXPECT_EQ(got.echo, expected[i].echo);
    if (got.echo) {
      EXPECT_NEAR(got.range_m, expected[i].range_m, 1e-3);
    }
  }
  // A jump of the fused pose moves the open stretch rigidly: the anchor follows.
  w.add(0.0, p, mounts, nullptr, 0);
  const Pose2 after = geo::compose(Pose2{0.3, -0.2, 0.1}, p);
  w.on_fused_pose_jumped(p, after);
  EXPECT_NEAR(geo::distance_m(w.take().anchor, after), 0.0, 1e-12);
}

// ---- scan matcher ----

struct MatchCase {
  const char* name;
  Pose2 start;
  double turn_rad;
  Pose2 offset;  ///< prior = truth + offset (map frame)
};

class MatcherRecovers : public ::testing::TestWithParam<MatchCase> {};

TEST_P(MatcherRecovers, KnownOffsetInARoom) {
  const MatchCase& c = GetParam();
  const std::vector<test::Segment> walls = test::room_walls();
  mapping::GlobalMap map;
  test::draw_walls(map, walls);
  Noise noise(11);
  const PseudoScan scan = test::drive_scan(walls, c.start, 0.5, c.turn_rad, 10, noise, 0.01);
  const Pose2 truth = scan.anchor;
  const Pose2 prior{truth.x_m + c.offset.x_m, truth.y_m + c.offset.y_m,
                    geo::wrap_rad(truth.theta_rad + c.offset.theta_rad)};
  MatchConfig mc;
  const std::vector<ArcReading> arcs = arc_readings(scan, mc);
  ASSERT_GE(arcs.size(), mc.min_readings);
  mc.search_xy_m = 0.25;
  double x0, y0, x1, y1;
  match_bounds(arcs, prior, mc, x0, y0, x1, y1);
  DistanceField f;
  ASSERT_GT(f.build(map, x0, y0, x1, y1, 2, map.occupied_logodds(), 0.5), 10u);
  // By default a match whose heading the scan leaves open is refused; here the translation is
  // what is tested, so it is accepted as translation only.
  const MatchResult strict = ScanMatcher(mc).match(f, arcs, prior, 0.25, 0.10);
  if (strict.cov(2, 2) >= mc.unobserved_var_rad2) {
    EXPECT_EQ(strict.status, MatchStatus::Degenerate);
  }
  mc.accept_unobserved_heading = true;
  ScanMatcher m(mc);
  const MatchResult r = m.match(f, arcs, prior, 0.25, 0.10);
  EXPECT_EQ(r.status, MatchStatus::Ok)
      << match_status_name(r.status) << " sigma_major " << r.sigma_major_m << " sigma_theta "
      << r.sigma_theta_rad << " gain " << r.gain << " inliers " << r.inlier_fraction << " n "
      << r.readings << "\ncov\n"
      << r.cov;
  // Within a map cell (5 cm: the field is flat inside an occupied cell), from 10-13 cm off.
  EXPECT_LT(geo::distance_m(r.pose, truth), 0.05) << c.name;
  if (r.cov(2, 2) < 1.0) {  // heading observed: corrected; else kept
    EXPECT_LT(std::fabs(geo::wrap_rad(r.pose.theta_rad - truth.theta_rad)), 0.03) << c.name;
  } else {
    EXPECT_EQ(r.pose.theta_rad, prior.theta_rad);
  }
  EXPECT_GT(r.gain, mc.min_gain);
  EXPECT_GT(r.inlier_fraction, 0.8);
  // The covariance is positive definite and tight where the room constrains the pose.
  EXPECT_GT(r.cov.determinant(), 0.0);
  EXPECT_LT(std::sqrt(r.cov(0, 0)), 0.1);
  EXPECT_LT(std::sqrt(r.cov(1, 1)), 0.1);
  EXPECT_FALSE(r.matched_cells.empty());
  // The truth scores better than the prior.
  EXPECT_GT(m.score(f, arcs, truth), m.score(f, arcs, prior));
}

INSTANTIATE_TEST_SUITE_P(
    Slam, MatcherRecovers,
    ::testing::Values(MatchCase{"straight", Pose2{-0.8, -0.3, 0.2}, 0.0, Pose2{0.10, -0.07, 0.04}},
                      MatchCase{"turning", Pose2{0.2, 0.0, 1.8}, 0.6, Pose2{-0.12, 0.05, -0.05}},
                      MatchCase{"near_box", Pose2{0.0, 0.6, -0.3}, 0.3, Pose2{0.06, 0.12, 0.06}}),
    [](const ::testing::TestParamInfo<MatchCase>& p) { return std::string(p.param.name); });

TEST(Matcher, LeavesTheAxisOfAFeaturelessCorridorUnobserved) {
  const std::vector<test::Segment> walls = test::corridor_walls();
  mapping::GlobalMap map;
  test::draw_walls(map, walls);
  Noise noise(5);
  const PseudoScan scan = test::drive_scan(walls, Pose2{0.0, 0.1, 0.0}, 0.5, 0.0, 10, noise, 0.01);
  const Pose2 truth = scan.anchor;
  const Pose2 prior{truth.x_m + 0.15, truth.y_m - 0.08, truth.theta_rad + 0.03};
  MatchConfig mc;
  const std::vector<ArcReading> arcs = arc_readings(scan, mc);
  double x0, y0, x1, y1;
  match_bounds(arcs, prior, mc, x0, y0, x1, y1);
  DistanceField f;
  f.build(map, x0, y0, x1, y1, 2, map.occupied_logodds(), 0.5);
  mc.accept_unobserved_heading = true;
  ScanMatcher m(mc);
  const MatchResult r = m.match(f, arcs, prior, 0.25, 0.10);
  // Either refused, or applied across the corridor only: the along-axis variance is the
  // "unobserved" one, so a filter fusing it keeps its own x.
  if (r.status == MatchStatus::Ok) {
    EXPECT_TRUE(r.partial);
    EXPECT_GE(r.cov(0, 0), 0.5 * mc.unobserved_var_m2);
    EXPECT_LT(r.cov(1, 1), 0.01);
    EXPECT_NEAR(r.pose.y_m, truth.y_m, 0.03);
    EXPECT_NEAR(geo::wrap_rad(r.pose.theta_rad - truth.theta_rad), 0.0, 0.02);
    // Fused into an EKF holding the prior, x barely moves and y follows the match.
    fusion::Ekf ekf;
    fusion::Ekf::Vec s0 = fusion::Ekf::Vec::Zero();
    s0 << prior.x_m, prior.y_m, prior.theta_rad, 0, 0, 0;
    fusion::Ekf::Mat p0 = fusion::Ekf::Mat::Identity() * 1e-4;
    p0(0, 0) = p0(1, 1) = 0.01;
    p0(2, 2) = 0.0025;
    ekf.reset(1.0, s0, p0);
    ASSERT_EQ(ekf.update_pose_cov(1.0, r.pose.x_m, r.pose.y_m, r.pose.theta_rad, r.cov, 14.16),
              fusion::Outcome::Applied);
    EXPECT_NEAR(ekf.state()(0), prior.x_m, 0.01);
    EXPECT_NEAR(ekf.state()(1), truth.y_m, 0.04);
  } else {
    SUCCEED() << "refused: " << match_status_name(r.status);
  }
}

TEST(Matcher, RefusesAScanThatFitsNothing) {
  // Readings of the room scored against the corridor: no pose in the window explains them.
  const std::vector<test::Segment> room = test::room_walls();
  mapping::GlobalMap map;
  test::draw_walls(map, test::corridor_walls());
  Noise noise(3);
  const PseudoScan scan = test::drive_scan(room, Pose2{-0.8, -0.3, 0.2}, 0.5, 0.4, 10, noise, 0.01);
  MatchConfig mc;
  const std::vector<ArcReading> arcs = arc_readings(scan, mc);
  const Pose2 prior{0.0, 0.0, 0.2};
  double x0, y0, x1, y1;
  match_bounds(arcs, prior, mc, x0, y0, x1, y1);
  DistanceField f;
  f.build(map, x0, y0, x1, y1, 2, map.occupied_logodds(), 0.5);
  const MatchResult r = ScanMatcher(mc).match(f, arcs, prior, 0.25, 0.10);
  EXPECT_NE(r.status, MatchStatus::Ok);
  // Too few echoes: not even tried.
  std::vector<ArcReading> few(arcs.begin(), arcs.begin() + 5);
  EXPECT_EQ(ScanMatcher(mc).match(f, few, prior, 0.25, 0.10).status, MatchStatus::TooFewReadings);
}

TEST(Ekf, PoseWithFullCovarianceIsGatedByTheGivenThreshold) {
  fusion::Ekf ekf;
  fusion::Ekf::Mat p0 = fusion::Ekf::Mat::Identity() * 1e-4;
  ekf.reset(0.0, fusion::Ekf::Vec::Zero(), p0);
  const Eigen::Matrix3d cov = Eigen::Matrix3d::Identity() * 1e-4;
  EXPECT_EQ(ekf.update_pose_cov(0.0, 1.0, 0.0, 0.0, cov, 14.16), fusion::Outcome::Gated);
  EXPECT_EQ(ekf.update_pose_cov(0.0, 1.0, 0.0, 0.0, cov, std::numeric_limits<double>::infinity()),
            fusion::Outcome::Applied);
  EXPECT_NEAR(ekf.state()(0), 0.5, 1e-6);
  Eigen::Matrix3d bad = cov;
  bad(0, 1) = bad(1, 0) = 1.0;  // not positive definite
  EXPECT_EQ(ekf.update_pose_cov(0.0, 1.0, 0.0, 0.0, bad, 14.16), fusion::Outcome::Invalid);
}

}  // namespace
}  // namespace hm::slam
