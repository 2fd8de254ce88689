// MapCorrection end to end on a synthetic room: a robot whose odometry drifts (heading error per
// metre driven, scale error) drives two laps; its readings, at the fused pose, build the map and
// are matched against it. The corrected estimate must end nearer the truth than the odometry.
//
// Measured (release build, 2026-12-25): without slam the run ends 0.45 m off; with it 0.14 m, 8 of
// 14 pseudo-scans applied. History: over 0.5 m stretches it was 1 match applied of 44 (most
// refused as degenerate in heading: a sonar pseudo-scan's heading rests on the stretch's lever
// arm); 3 m stretches and matches applied at any gain made it pass (map_correction.cpp,
// rationale). It takes 3.5 s in Release; under ASan it is skipped (the Release pass runs it).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "hm/bridge/fusion/odometry_fusion.hpp"
#include "hm/bridge/slam/map_correction.hpp"
#include "slam_test_util.hpp"

namespace hm::slam {
namespace {

using geo::Pose2;

/// Truth poses every 0.1 s: straight legs at 0.2 m/s between the corners, 90 degree turns in place.
std::vector<Pose2> laps(int n) {
  const double xs[] = {-1.4, 1.5, 1.5, -1.4}, ys[] = {-1.1, -1.1, 1.1, 1.1};
  std::vector<Pose2> out;
  Pose2 p{xs[0], ys[0], 0.0};
  for (int lap = 0; lap < n; ++lap) {
    for (int c = 0; c < 4; ++c) {
      const double tx = xs[(c + 1) % 4], ty = ys[(c + 1) % 4];
      const double len = std::hypot(tx - p.x_m, ty - p.y_m);
      const int steps = static_cast<int>(std::ceil(len / 0.02));
      const double x0 = p.x_m, y0 = p.y_m;
      for (int k = 1; k <= steps; ++k) {
        p.x_m = x0 + (tx - x0) * k / steps;
        p.y_m = y0 + (ty - y0) * k / steps;
        out.push_back(p);
      }
      const double th0 = p.theta_rad;
      for (int k = 1; k <= 10; ++k) {
        p.theta_rad = geo::wrap_rad(th0 + geo::kPi / 2.0 * k / 10.0);
        out.push_back(p);
      }
    }
  }
  return out;
}

struct RunResult {
  double end_m = 0.0;
  double max_m = 0.0;
  SlamCounters counters;
};

RunResult drive(bool slam_on) {
  const std::vector<test::Segment> walls = test::room_walls();
  const std::vector<mapping::SonarMount> mounts = test::ring_mounts();
  const std::vector<Pose2> truth = laps(2);
  fusion::OdometryFusion fusion;
  SlamConfig cfg;
  cfg.enabled = slam_on;
  MapCorrection mc(cfg, fusion, nullptr);
  mapping::GlobalMap map;
  test::Noise noise(17);
  Pose2 odo = truth[0];
  fusion::WheelReport wheels;
  RunResult r;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (i > 0) {
      Pose2 rel = geo::relative(truth[i - 1], truth[i]);
      const double ds = std::hypot(rel.x_m, rel.y_m);
      rel.x_m *= 1.01;                                     // 1 % scale error
      rel.theta_rad += 0.006 * ds + 0.01 * rel.theta_rad;  // 0.34 deg per metre, 1 % per turn
      odo = geo::compose(odo, rel);
      wheels.enc_left_counts += static_cast<int32_t>(std::lround(ds * 1000.0)) + 1;
      wheels.enc_right_counts += static_cast<int32_t>(std::lround(ds * 1000.0)) + 1;
    }
    const double t_s = 0.1 * double(i + 1);
    fusion.on_odometry(t_s, odo, wheels);
    const std::vector<mapping::RangeReading> rr = test::fire(walls, mounts, truth[i], noise, 0.01);
    if (slam_on) mc.on_batch(t_s, fusion.pose(), mounts, rr.data(), rr.size(), map);
    const double e = geo::distance_m(fusion.pose(), truth[i]);
    r.max_m = std::max(r.max_m, e);
    r.end_m = e;
  }
  r.counters = mc.counters();
  return r;
}

TEST(MapCorrection, TwoLapsEndNearerTheTruthThanTheOdometry) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "3.5 s in Release, minutes under ASan: the Release pass runs it";
#endif
  const RunResult off = drive(false);
  const RunResult on = drive(true);
  ASSERT_GT(off.end_m, 0.15) << "the odometry must drift for the test to mean something";
  EXPECT_GT(on.counters.matches_applied, 5u);
  const SlamCounters& c = on.counters;
  EXPECT_LT(on.end_m, 0.5 * off.end_m)
      << "on " << on.end_m << " off " << off.end_m << "; scans " << c.pseudo_scans << " applied "
      << c.matches_applied << " partial " << c.matches_partial << " loops " << c.loop_closures
      << " gate " << c.refused_filter_gate << " no_gain " << c.refused[size_t(MatchStatus::NoGain)]
      << " edge " << c.refused[size_t(MatchStatus::AtEdge)] << " low "
      << c.refused[size_t(MatchStatus::LowInliers)] << " degenerate "
      << c.refused[size_t(MatchStatus::Degenerate)];
  EXPECT_LT(on.max_m, off.max_m);
  RecordProperty("end_off_m", std::to_string(off.end_m));
  RecordProperty("end_on_m", std::to_string(on.end_m));
  std::printf("end off %.3f m on %.3f m, max off %.3f m on %.3f m, %llu of %llu applied\n",
              off.end_m, on.end_m, off.max_m, on.max_m, (unsigned long long)c.matches_applied,
              (unsigned long long)c.pseudo_scans);
}

}  // namespace
}  // namespace hm::slam
