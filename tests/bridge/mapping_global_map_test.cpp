// GlobalMap: growth, strip assembly, class changes, and the sonar model regions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "hm/bridge/mapping/global_map.hpp"

namespace hm::mapping {
namespace {

TEST(GlobalMap, GrowsInAllDirectionsAndKeepsOldCells) {
  MapConfig cfg;
  cfg.chunk_cells = 16;
  GlobalMap map(cfg);
  EXPECT_EQ(map.width(), 0);
  const Cell cells[] = {{0, 0}, {100, 3}, {-77, 5}, {4, 250}, {-3, -190}, {-500, -500}, {400, 400}};
  uint8_t code = 1;
  uint64_t version = map.geometry_version();
  for (const Cell& c : cells) {
    map.set_count_code(c, code);
    map.add_logodds(c, -0.1 * code);
    EXPECT_GT(map.geometry_version(), version);
    version = map.geometry_version();
    // Every earlier cell still holds its values.
    uint8_t k = 1;
    for (const Cell& old : cells) {
      EXPECT_EQ(map.count_code(old), k) << old.x << "," << old.y;
      EXPECT_NEAR(map.logodds(old), -0.1 * k, 1e-6);
      if (old == c) {
        break;
      }
      ++k;
    }
    EXPECT_EQ(map.width() % 16, 0);
    EXPECT_EQ(map.origin_x() % 16, 0);
    ++code;
  }
  EXPECT_EQ(map.count_code(Cell{1, 1}), 0);
  EXPECT_EQ(map.count_code(Cell{100000, 0}), 0);  // outside: never observed
  Cell lo{};
  Cell hi{};
  ASSERT_TRUE(map.observed_bounds(lo, hi));
  EXPECT_EQ(lo, (Cell{-500, -500}));
  EXPECT_EQ(hi, (Cell{400, 400}));
}

TEST(GlobalMap, ChangeLogIsBounded) {
  GlobalMap map;
  map.ensure_contains(Cell{0, 0}, Cell{10, 10});  // 64 x 64 = 4096 cells after chunking
  bool overflowed = true;
  map.add_logodds(Cell{1, 1}, 3.0);
  EXPECT_EQ(map.take_class_changes(&overflowed).size(), 1u);
  EXPECT_FALSE(overflowed);
  for (int i = 0; i < 5000; ++i) {  // flip one cell 5000 times without draining
    map.add_logodds(Cell{2, 2}, (i % 2 == 0) ? 3.0 : -3.0);
  }
  EXPECT_TRUE(map.take_class_changes(&overflowed).empty());
  EXPECT_TRUE(overflowed);
  map.add_logodds(Cell{3, 3}, 3.0);
  EXPECT_EQ(map.take_class_changes(&overflowed).size(), 1u);
  EXPECT_FALSE(overflowed);
}

TEST(GlobalMap, NoReallocationInsideAllocation) {
  GlobalMap map;
  map.set_count_code(Cell{1, 1}, 3);
  const uint64_t v = map.geometry_version();
  map.set_count_code(Cell{2, 2}, 3);
  EXPECT_EQ(map.geometry_version(), v);
}

TEST(GlobalMap, StripAssemblyAlongBothAxes) {
  GlobalMap map;
  map.apply_strip(CountStrip{-3, 7, proto::StripAxis::Row, {1, 2, 0, 15, 9}});
  EXPECT_EQ(map.count_code(Cell{-3, 7}), 1);
  EXPECT_EQ(map.count_code(Cell{-2, 7}), 2);
  EXPECT_EQ(map.count_code(Cell{-1, 7}), 0);
  EXPECT_EQ(map.count_code(Cell{0, 7}), 15);
  EXPECT_EQ(map.count_code(Cell{1, 7}), 9);
  EXPECT_EQ(map.count_code(Cell{2, 7}), 0);
  // A Y strip crossing the X strip: code 0 keeps what the X strip delivered.
  map.apply_strip(CountStrip{-2, 5, proto::StripAxis::Column, {4, 0, 0, 6}});
  EXPECT_EQ(map.count_code(Cell{-2, 5}), 4);
  EXPECT_EQ(map.count_code(Cell{-2, 6}), 0);
  EXPECT_EQ(map.count_code(Cell{-2, 7}), 2);
  EXPECT_EQ(map.count_code(Cell{-2, 8}), 6);
  // Live deltas overwrite, out-of-range codes clamp.
  map.set_count_code(Cell{-2, 7}, 3);
  EXPECT_EQ(map.count_code(Cell{-2, 7}), 3);
  map.set_count_code(Cell{-2, 7}, 200);
  EXPECT_EQ(map.count_code(Cell{-2, 7}), 15);
  // Counts never change the class layer.
  EXPECT_EQ(map.cell_class(Cell{-2, 7}), CellClass::Unknown);
}

TEST(GlobalMap, ClassificationThresholdsAndChangeLog) {
  GlobalMap map;
  const double occ = std::log(0.65 / 0.35);
  const double fre = std::log(0.196 / 0.804);
  EXPECT_NEAR(map.occupied_logodds(), occ, 1e-12);
  EXPECT_NEAR(map.free_logodds(), fre, 1e-12);
  const Cell c{3, -4};
  map.add_logodds(c, occ + 0.01);
  EXPECT_EQ(map.cell_class(c), CellClass::Occupied);
  map.add_logodds(c, -(occ + 0.01) + fre - 0.01);
  EXPECT_EQ(map.cell_class(c), CellClass::Free);
  map.add_logodds(c, 0.1);
  EXPECT_EQ(map.cell_class(c), CellClass::Unknown);
  map.add_logodds(c, 100.0);
  EXPECT_NEAR(map.logodds(c), map.config().logodds_max, 1e-6);
  const std::vector<Cell> ch = map.take_class_changes();
  EXPECT_EQ(ch.size(), 4u);  // occ, free, unknown, occ
  EXPECT_TRUE(map.take_class_changes().empty());
  map.add_logodds(c, -1000.0);
  EXPECT_NEAR(map.logodds(c), map.config().logodds_min, 1e-6);
}

// Independent reference of the lecture's Region II update (double precision): P(occ) = 0.5 - 0.2 w.
double reference_free_delta(double r, double alpha, double beta) {
  const double w = 0.5 * ((4.0 - r) / 4.0 + (beta - alpha) / beta);
  const double p = 0.5 - 0.2 * w;
  return std::log(p / (1.0 - p));
}

TEST(SonarModel, FreeDeltaMatchesTheLectureRegionII) {
  const SonarModelParams p;  // R = 4, free_min 0.30
  for (double r : {0.1, 0.7, 1.5, 1.94, 3.9}) {
    for (double a : {0.0, 0.1, 0.24}) {
      EXPECT_NEAR(sonar_free_delta(p, 0.25, r, a), reference_free_delta(r, a, 0.25), 1e-12);
      const double d = sonar_detection_prob(p, 0.25, r, a);
      EXPECT_GT(d, 0.0);
      EXPECT_LT(d, 0.58);  // 0.4 / 0.7 on the axis at the sensor
    }
  }
  EXPECT_EQ(sonar_detection_prob(p, 0.25, 1.0, 0.26), 0.0);  // outside the cone
  EXPECT_GT(sonar_detection_prob(p, 0.25, 1.0, 0.0), sonar_detection_prob(p, 0.25, 1.0, 0.2));
  EXPECT_GT(sonar_detection_prob(p, 0.25, 0.5, 0.1), sonar_detection_prob(p, 0.25, 2.5, 0.1));
}

TEST(SonarModel, TableMatchesTheFormulas) {
  const SonarModelParams p;
  const SonarTable t(p, 0.26, 0.025);
  for (double r : {0.05, 0.5, 1.37, 2.9, 3.99}) {
    for (double a : {0.0, 0.05, 0.13, 0.25}) {
      // One range step (0.025 m) and one tangent step of error at most.
      EXPECT_NEAR(t.free_delta(r, std::tan(a)), sonar_free_delta(p, 0.26, r, a), 0.03)
          << r << " " << a;
      EXPECT_NEAR(t.detect(r, std::tan(a)), sonar_detection_prob(p, 0.26, r, a), 0.02)
          << r << " " << a;
    }
  }
  for (double x : {-5.0, -1.3, 0.0, 0.4, 2.2, 5.0}) {
    EXPECT_NEAR(t.normal_cdf(x), 0.5 * std::erfc(-x / std::sqrt(2.0)), 1e-3) << x;
    EXPECT_NEAR(t.normal_peak(x), std::fabs(x) >= 4.0 ? 0.0 : std::exp(-0.5 * x * x), 1e-3) << x;
  }
}

TEST(SonarModel, ArcDeltaExplainsAway) {
  // Alone on the arc, a cell takes strong evidence; when another cell surely returns the echo,
  // almost none; never negative.
  EXPECT_GT(arc_occupied_delta(0.5, 1.0, 0.05), 2.0);
  EXPECT_LT(arc_occupied_delta(0.5, 0.05, 0.05), 0.05);
  EXPECT_GE(arc_occupied_delta(0.5, 0.0, 0.05), 0.0);
  EXPECT_EQ(arc_occupied_delta(0.0, 1.0, 0.05), 0.0);
}

TEST(SonarModel, MountToWorld) {
  const SonarMount m{0.1, 0.05, 0.5, 0.2};
  const SonarReading r = make_reading(Pose2{1.0, 2.0, 1.5707963267948966}, m, 0.8, true);
  EXPECT_NEAR(r.x_m, 1.0 - 0.05, 1e-12);  // robot faces +y: forward 0.1 -> +y, left 0.05 -> -x
  EXPECT_NEAR(r.y_m, 2.0 + 0.1, 1e-12);
  EXPECT_NEAR(r.theta_rad, 1.5707963267948966 + 0.5, 1e-12);
  EXPECT_EQ(r.range_m, 0.8);
  EXPECT_EQ(r.half_angle_rad, 0.2);
  EXPECT_TRUE(r.echo);
}

class SonarMap : public ::testing::Test {
 protected:
  SonarMap() : map_(cfg()) {}
  static MapConfig cfg() {
    MapConfig c;
    c.resolution_m = 0.05;
    return c;
  }
  // Log-odds of the cell containing the point at distance r, angle a from a beam along +x from
  // the centre of cell (0, 0) (so cells on the axis have alpha = 0 exactly).
  double at(double r, double a) const {
    return map_.logodds(map_.cell_of(kX + r * std::cos(a), kY + r * std::sin(a)));
  }
  static constexpr double kX = 0.025;
  static constexpr double kY = 0.025;
  GlobalMap map_;
};

TEST_F(SonarMap, EchoRegions) {
  SonarReading rd;
  rd.x_m = kX;
  rd.y_m = kY;
  rd.theta_rad = 0.0;
  rd.range_m = 1.525;
  rd.half_angle_rad = 0.2;
  map_.integrate_sonar(rd);
  // The arc: occupied evidence, strongest on the axis. (On the axis, the cell centred at 1.55 m
  // has its near face at the measured range.)
  const double off = std::max({at(1.5, 0.15), at(1.525, 0.15), at(1.55, 0.15), at(1.575, 0.15)});
  EXPECT_GT(off, 0.0);
  EXPECT_GT(at(1.55, 0.0), off);
  // Region II: free evidence, stronger near the axis and near the sensor.
  EXPECT_LT(at(0.8, 0.0), 0.0);
  EXPECT_LT(at(0.4, 0.0), at(1.2, 0.0));
  EXPECT_LT(at(1.0, 0.0), at(1.0, 0.17));
  // Beyond the range, and outside the cone: untouched.
  EXPECT_EQ(at(1.7, 0.0), 0.0);
  EXPECT_EQ(at(3.0, 0.0), 0.0);
  EXPECT_EQ(at(1.0, 0.5), 0.0);
  EXPECT_EQ(at(1.0, -0.5), 0.0);
  EXPECT_FALSE(map_.logodds_seen(map_.cell_of(1.7, 0.0)));
}

TEST_F(SonarMap, EchoesFromSeveralPosesClassify) {
  // A post at 1.0 m from every pose: one pose alone cannot tell where on its arc the echo came
  // from (its readings are not independent evidence), several poses can.
  const double tx = 0.3 + 1.0 * std::cos(1.2);
  const double ty = -0.2 + 1.0 * std::sin(1.2);
  for (int i = 0; i < 5; ++i) {
    for (double a : {0.8, 1.0, 1.2, 1.4, 1.6}) {
      SonarReading rd;
      rd.x_m = tx - std::cos(a);
      rd.y_m = ty - std::sin(a);
      rd.theta_rad = a;
      rd.range_m = 1.0;
      rd.half_angle_rad = 0.15;
      map_.integrate_sonar(rd);
    }
  }
  const double c = std::cos(1.2);
  const double s = std::sin(1.2);
  const Cell post = map_.cell_of(tx, ty);
  const Cell behind = map_.cell_of(tx + 0.05 * c, ty + 0.05 * s);
  EXPECT_TRUE(map_.cell_class(post) == CellClass::Occupied ||
              map_.cell_class(behind) == CellClass::Occupied);
  EXPECT_EQ(map_.cell_class(map_.cell_of(0.3 + 0.5 * c, -0.2 + 0.5 * s)), CellClass::Free);
  EXPECT_EQ(map_.cell_class(map_.cell_of(0.3 + 1.3 * c, -0.2 + 1.3 * s)), CellClass::Unknown);
}

TEST_F(SonarMap, NoEchoNeverMarksObstacles) {
  SonarReading rd;
  rd.x_m = kX;
  rd.y_m = kY;
  rd.theta_rad = 0.7;
  rd.half_angle_rad = 0.25;
  rd.echo = false;
  rd.range_m = 4.0;
  for (int i = 0; i < 20; ++i) {
    map_.integrate_sonar(rd);
  }
  // An echo beyond the maximum range is a no-echo too.
  SonarReading far = rd;
  far.echo = true;
  far.range_m = 6.0;
  map_.integrate_sonar(far);
  for (int32_t y = map_.origin_y(); y < map_.origin_y() + map_.height(); ++y) {
    for (int32_t x = map_.origin_x(); x < map_.origin_x() + map_.width(); ++x) {
      ASSERT_LE(map_.logodds(Cell{x, y}), 0.0) << x << "," << y;
    }
  }
  EXPECT_EQ(map_.cell_class(map_.cell_of(kX + 1.5 * std::cos(0.7), kY + 1.5 * std::sin(0.7))),
            CellClass::Free);
  EXPECT_EQ(at(2.2, 0.7), 0.0);  // beyond the free limit: untouched
}

TEST_F(SonarMap, TooShortReadingIgnored) {
  SonarReading rd;
  rd.range_m = 0.01;
  map_.integrate_sonar(rd);
  EXPECT_EQ(map_.width(), 0);
}

}  // namespace
}  // namespace hm::mapping
