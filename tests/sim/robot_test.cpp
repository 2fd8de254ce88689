// Differential-drive robot: motor lag, encoders (quadrature and single channel), systematic error
// and slip against exact odometry, collisions, determinism by seed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "hm/sim/robot.hpp"
#include "hm/sim/sim_error.hpp"
#include "hm/sim/world.hpp"

using hm::sim::DriveConfig;
using hm::sim::EncoderEdge;
using hm::sim::EncoderType;
using hm::sim::Pose2;
using hm::sim::Rng;
using hm::sim::RobotSim;
using hm::sim::World;

namespace {

// 10 x 10 m of free 2 cm cells.
World open_world() {
  return World(500, 500, 0.02, Pose2{}, std::vector<int16_t>(250000, 0));
}

DriveConfig exact_drive() {
  DriveConfig d;  // thesis-like, no errors
  d.wheel_diameter_m = 0.042;
  d.base_width_m = 0.15;
  d.robot_radius_m = 0.1;
  d.counts_per_rev = 48;
  d.gear_ratio = 48;
  d.max_motor_rpm = 9600;
  d.motor_tau_s = 0.05;
  return d;
}

void run(RobotSim& r, double l, double rt, double seconds, uint64_t dt_us = 1000) {
  r.set_duty(l, rt);
  const uint64_t n =
      static_cast<uint64_t>(std::llround(seconds * 1e6 / static_cast<double>(dt_us)));
  for (uint64_t i = 0; i < n; ++i) r.step(dt_us);
}

// Dead reckoning from encoder counts with the NOMINAL parameters (what the firmware does),
// integrated per step with the exact arc formula.
struct Odometry {
  double x, y, th;
  int64_t last_l = 0, last_r = 0;
  void update(const RobotSim& r) {
    const DriveConfig& d = r.config();
    const double m_per_count = M_PI * d.wheel_diameter_m / r.counts_per_wheel_rev();
    const double sl = static_cast<double>(r.encoder_count(0) - last_l) * m_per_count;
    const double sr = static_cast<double>(r.encoder_count(1) - last_r) * m_per_count;
    last_l = r.encoder_count(0);
    last_r = r.encoder_count(1);
    const double ds = 0.5 * (sl + sr), dth = (sr - sl) / d.base_width_m;
    x += ds * std::cos(th + 0.5 * dth);
    y += ds * std::sin(th + 0.5 * dth);
    th += dth;
  }
};

}  // namespace

TEST(Robot, StraightRunFollowsFirstOrderMotorLag) {
  const World w = open_world();
  RobotSim r(exact_drive(), w, Pose2{1.0, 5.0, 0.0}, Rng(1));
  run(r, 1.0, 1.0, 2.0);
  // Wheel speed w(t) = W (1 - e^(-t/tau)); angle = W (T - tau (1 - e^(-T/tau))).
  const double W = 9600.0 / 48.0 * 2.0 * M_PI / 60.0, tau = 0.05, T = 2.0;
  const double angle = W * (T - tau * (1.0 - std::exp(-T / tau)));
  EXPECT_NEAR(r.pose().x_m, 1.0 + angle * 0.021, 1e-9);
  EXPECT_NEAR(r.pose().y_m, 5.0, 1e-12);
  EXPECT_NEAR(r.pose().theta_rad, 0.0, 1e-12);
  EXPECT_NEAR(r.wheel_speed_rad_s(0), W * (1.0 - std::exp(-T / tau)), 1e-9);
  EXPECT_EQ(r.encoder_count(0), static_cast<int64_t>(std::floor(angle / (2 * M_PI) * 48.0)));
  EXPECT_EQ(r.encoder_count(1), r.encoder_count(0));
  EXPECT_NEAR(r.distance_m(), angle * 0.021, 1e-9);
  EXPECT_EQ(r.collisions(), 0u);
}

TEST(Robot, QuadratureEdgesFollowGrayCodeBothWays) {
  const World w = open_world();
  RobotSim r(exact_drive(), w, Pose2{5.0, 5.0, 0.0}, Rng(1));
  run(r, 0.5, 0.5, 1.0);
  std::vector<EncoderEdge> fwd = r.take_edges();
  int a = 0, b = 0;
  int64_t count = 0;
  uint64_t last_t = 0;
  for (const EncoderEdge& e : fwd) {
    if (e.wheel != 0) continue;
    EXPECT_GE(e.t_us, last_t);
    last_t = e.t_us;
    const int old_phase = (a == 0 && b == 0) ? 0 : (a == 1 && b == 0) ? 1 : (a == 1) ? 2 : 3;
    (e.channel == 0 ? a : b) = e.level;
    const int new_phase = (a == 0 && b == 0) ? 0 : (a == 1 && b == 0) ? 1 : (a == 1) ? 2 : 3;
    ASSERT_EQ((new_phase - old_phase + 4) % 4, 1) << "forward is 00 -> 10 -> 11 -> 01";
    ++count;
  }
  EXPECT_EQ(count, r.encoder_count(0));
  EXPECT_GT(count, 20);
  run(r, -0.5, -0.5, 3.0);
  for (const EncoderEdge& e : r.take_edges()) {
    if (e.wheel != 0) continue;
    const int old_phase = (a == 0 && b == 0) ? 0 : (a == 1 && b == 0) ? 1 : (a == 1) ? 2 : 3;
    (e.channel == 0 ? a : b) = e.level;
    const int new_phase = (a == 0 && b == 0) ? 0 : (a == 1 && b == 0) ? 1 : (a == 1) ? 2 : 3;
    const int d = (new_phase - old_phase + 4) % 4;
    ASSERT_TRUE(d == 1 || d == 3);
    count += d == 1 ? 1 : -1;
  }
  EXPECT_EQ(count, r.encoder_count(0));
  EXPECT_LT(r.encoder_count(0), 0) << "drove back further than forward";
  EXPECT_EQ(a, r.encoder_level(0, 0));
  EXPECT_EQ(b, r.encoder_level(0, 1));
}

TEST(Robot, SingleChannelCountsRiseInBothDirections) {
  const World w = open_world();
  DriveConfig d = exact_drive();
  d.encoder = EncoderType::SingleChannel;
  d.counts_per_rev = 16;
  RobotSim r(d, w, Pose2{5.0, 5.0, 0.0}, Rng(1));
  run(r, 0.5, 0.5, 1.0);
  const int64_t after_fwd = r.encoder_count(0);
  EXPECT_GT(after_fwd, 0);
  run(r, -0.5, -0.5, 1.0);
  EXPECT_GT(r.encoder_count(0), after_fwd);
  for (const EncoderEdge& e : r.take_edges()) EXPECT_EQ(e.channel, 0);
  EXPECT_EQ(r.encoder_level(0, 1), 0);
}

TEST(Robot, ExactOdometryMatchesWhenThereIsNoError) {
  const World w = open_world();
  RobotSim r(exact_drive(), w, Pose2{3.0, 3.0, 0.0}, Rng(5));
  Odometry odo{3.0, 3.0, 0.0};
  const double duties[][2] = {{0.6, 0.6}, {0.3, 0.7}, {-0.4, 0.4}, {0.8, 0.5}};
  for (const auto& du : duties) {
    r.set_duty(du[0], du[1]);
    for (int i = 0; i < 1500; ++i) {
      r.step(1000);
      odo.update(r);
    }
  }
  // Quantisation: one count is 2.7 mm of wheel travel.
  EXPECT_NEAR(odo.x, r.pose().x_m, 0.01);
  EXPECT_NEAR(odo.y, r.pose().y_m, 0.01);
  EXPECT_NEAR(std::remainder(odo.th - r.pose().theta_rad, 2 * M_PI), 0.0, 0.04);
}

TEST(Robot, UnequalWheelsAndBaseErrorBendTheTruthNotTheOdometry) {
  const World w = open_world();
  DriveConfig d = exact_drive();
  d.right_diameter_error = 0.02;  // right wheel 2 % larger
  RobotSim r(d, w, Pose2{1.0, 5.0, 0.0}, Rng(5));
  Odometry odo{1.0, 5.0, 0.0};
  r.set_duty(0.8, 0.8);
  for (int i = 0; i < 3000; ++i) {
    r.step(1000);
    odo.update(r);
  }
  // Same rotation on both wheels: odometry believes in a straight line...
  EXPECT_NEAR(odo.th, 0.0, 1e-9);
  // ...while the truth turns left by (s_r - s_l) / b with s_r = 1.02 s_l.
  const double s_l =
      static_cast<double>(r.encoder_count(0)) * (M_PI * 0.042 / 48.0);  // within one count
  const double expect_th = 0.02 * s_l / 0.15;
  EXPECT_NEAR(r.pose().theta_rad, expect_th, 0.002 + 0.02 * (M_PI * 0.042 / 48.0) / 0.15);
  EXPECT_GT(r.pose().theta_rad, 0.05);

  // Base-width error: a commanded spin turns less than the odometry thinks.
  DriveConfig e = exact_drive();
  e.base_width_error = 0.05;
  RobotSim s(e, w, Pose2{5.0, 5.0, 0.0}, Rng(5));
  Odometry o2{5.0, 5.0, 0.0};
  s.set_duty(-0.5, 0.5);
  double true_turn = 0.0, last = 0.0;
  for (int i = 0; i < 2000; ++i) {
    s.step(1000);
    o2.update(s);
    true_turn += std::remainder(s.pose().theta_rad - last, 2 * M_PI);
    last = s.pose().theta_rad;
  }
  EXPECT_NEAR(true_turn, o2.th / 1.05, 0.03);
}

TEST(Robot, SlipSpreadGrowsWithSquareRootOfDistance) {
  const World w = open_world();
  DriveConfig d = exact_drive();
  d.slip_sigma_sqrt_m = 0.01;
  const int runs = 300;
  double sum = 0.0, sum2 = 0.0, dist = 0.0;
  for (int k = 0; k < runs; ++k) {
    RobotSim r(d, w, Pose2{1.0, 5.0, 0.0}, Rng(1000 + static_cast<uint64_t>(k)));
    run(r, 1.0, 1.0, 1.0);
    // Exact wheel travel without slip, from the lag formula.
    const double W = 200.0 * 2 * M_PI / 60.0;
    dist = 0.021 * W * (1.0 - 0.05 * (1.0 - std::exp(-20.0)));
    const double along = (r.pose().x_m - 1.0) * std::cos(0.0);
    sum += along - dist;
    sum2 += (along - dist) * (along - dist);
  }
  const double mean = sum / runs;
  const double sd = std::sqrt(sum2 / runs - mean * mean);
  // Each wheel: sigma^2 = k^2 * D; the centre averages two: sigma = k sqrt(D / 2).
  const double expect = 0.01 * std::sqrt(dist / 2.0);
  EXPECT_NEAR(sd, expect, 0.15 * expect);
  EXPECT_NEAR(mean, 0.0, 4.0 * expect / std::sqrt(runs));
}

TEST(Robot, CollisionStopsAtContactAndIsCountedNeverPassesThrough) {
  // Wall with its face at x = 3.0 m (cells 150.. of 2 cm), 4 cm thick, then free space behind it.
  std::vector<int16_t> c(500 * 500, 0);
  for (int iy = 0; iy < 500; ++iy)
    for (int ix = 150; ix < 152; ++ix) c[static_cast<size_t>(iy * 500 + ix)] = 100;
  const World w(500, 500, 0.02, Pose2{}, c);
  RobotSim r(exact_drive(), w, Pose2{2.0, 5.0, 0.0}, Rng(2));
  r.set_duty(1.0, 1.0);
  for (int i = 0; i < 20000; ++i) {  // 20 s at full speed would be 8.8 m
    r.step(1000);
    ASSERT_TRUE(w.disc_free(r.pose().x_m, r.pose().y_m, 0.1)) << "inside the wall at step " << i;
    ASSERT_LT(r.pose().x_m, 3.0);
  }
  EXPECT_NEAR(r.pose().x_m, 3.0 - 0.1, 1e-4) << "stopped at the contact point";
  EXPECT_EQ(r.collisions(), 1u) << "pushing on is one collision";
  const int64_t stalled = r.encoder_count(0);
  run(r, 1.0, 1.0, 1.0);
  EXPECT_LE(r.encoder_count(0) - stalled, 1) << "wheels stall against the wall";
  run(r, -0.5, -0.5, 1.0);
  EXPECT_LT(r.pose().x_m, 2.8);
  run(r, 1.0, 1.0, 3.0);
  EXPECT_EQ(r.collisions(), 2u);
  // Fast diagonal approach with big steps: still never inside.
  RobotSim f(exact_drive(), w, Pose2{2.0, 5.0, 0.3}, Rng(2));
  f.set_duty(1.0, 0.9);
  for (int i = 0; i < 500; ++i) {
    f.step(20000);
    ASSERT_TRUE(w.disc_free(f.pose().x_m, f.pose().y_m, 0.1));
  }
  EXPECT_GE(f.collisions(), 1u);
}

TEST(Robot, StartInsideAWallIsAnError) {
  std::vector<int16_t> c(100 * 100, 0);
  c[50 * 100 + 50] = 100;
  const World w(100, 100, 0.02, Pose2{}, c);
  try {
    RobotSim r(exact_drive(), w, Pose2{1.05, 1.0, 0.0}, Rng(1));
    ADD_FAILURE() << "constructed";
  } catch (const hm::sim::SimError& e) {
    EXPECT_EQ(e.problem(),
              "robot start pose (1.050, 1.000) overlaps a wall (robot radius 0.100 m)");
  }
}

TEST(Robot, SameSeedSameTrajectoryDifferentSeedDifferent) {
  const World w = open_world();
  DriveConfig d = exact_drive();
  d.slip_sigma_sqrt_m = 0.005;
  auto trace = [&](uint64_t seed) {
    RobotSim r(d, w, Pose2{5.0, 5.0, 0.0}, Rng(seed));
    std::vector<double> out;
    for (int i = 0; i < 3000; ++i) {
      r.set_duty(0.7, 0.5 + 0.3 * std::sin(i * 0.01));
      r.step(1000);
      out.push_back(r.pose().x_m);
      out.push_back(r.pose().y_m);
      out.push_back(r.pose().theta_rad);
    }
    return out;
  };
  const std::vector<double> a = trace(77), b = trace(77), c = trace(78);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double))) << "byte-identical";
  EXPECT_NE(a, c);
}
