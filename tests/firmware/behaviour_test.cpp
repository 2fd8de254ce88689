// Behaviours and priority arbitration: prioritize() against a brute-force reference, the mode
// masks, and each behaviour's outputs against hand-derived or double-precision expectations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "hm/core/arbiter.hpp"
#include "hm/core/behaviour.hpp"

namespace {

using hm::BehaviourId;
using hm::DriveMode;
using hm::MotorCmd;

// ---------------------------------------------------------------- prioritize()

struct PrioCase {
  std::vector<hm::Process> procs;
  uint8_t winner;
};

TEST(Prioritize, HandTable) {
  const std::vector<PrioCase> cases = {
      {{}, hm::kNoProcess},
      {{{"a", 5, false, {1, 2}}}, hm::kNoProcess},
      {{{"a", 5, true, {1, 2}}}, 0},
      {{{"a", 5, true, {1, 2}}, {"b", 9, true, {3, 4}}}, 1},
      {{{"a", 9, true, {1, 2}}, {"b", 5, true, {3, 4}}}, 0},
      {{{"a", 9, false, {1, 2}}, {"b", 5, true, {3, 4}}, {"c", 7, false, {5, 6}}}, 1},
      {{{"a", 0, true, {1, 2}}, {"b", 255, false, {3, 4}}, {"c", 254, true, {5, 6}}}, 2},
  };
  for (size_t k = 0; k < cases.size(); ++k) {
    const auto& c = cases[k];
    MotorCmd out{99, 99};
    const uint8_t w = hm::prioritize(c.procs.empty() ? nullptr : c.procs.data(),
                                     static_cast<uint8_t>(c.procs.size()), &out);
    EXPECT_EQ(w, c.winner) << "case " << k;
    if (c.winner == hm::kNoProcess) {
      EXPECT_EQ(out.left_duty, 0);
      EXPECT_EQ(out.right_duty, 0);
    } else {
      EXPECT_EQ(out.left_duty, c.procs[c.winner].output.left_duty);
      EXPECT_EQ(out.right_duty, c.procs[c.winner].output.right_duty);
    }
  }
}

TEST(Prioritize, RandomAgainstSortReference) {
  std::mt19937 rng(42);
  for (int iter = 0; iter < 2000; ++iter) {
    const uint8_t n = static_cast<uint8_t>(rng() % 8);
    std::vector<uint8_t> prios(256);
    for (int i = 0; i < 256; ++i) prios[static_cast<size_t>(i)] = static_cast<uint8_t>(i);
    std::shuffle(prios.begin(), prios.end(), rng);
    std::vector<hm::Process> procs;
    for (uint8_t i = 0; i < n; ++i) {
      procs.push_back({"p",
                       prios[i],
                       (rng() & 1u) != 0,
                       {static_cast<int16_t>(rng() % 511), static_cast<int16_t>(rng() % 511)}});
    }
    // Reference: sort indices by priority descending, take the first enabled.
    std::vector<uint8_t> idx(n);
    for (uint8_t i = 0; i < n; ++i) idx[i] = i;
    std::sort(idx.begin(), idx.end(),
              [&](uint8_t a, uint8_t b) { return procs[a].priority > procs[b].priority; });
    uint8_t expect = hm::kNoProcess;
    for (uint8_t i : idx) {
      if (procs[i].enabled) {
        expect = i;
        break;
      }
    }
    MotorCmd out{};
    EXPECT_EQ(hm::prioritize(procs.data(), n, &out), expect);
  }
}

TEST(Arbiter, AddSetPrioritize) {
  hm::Arbiter<4> arb;
  EXPECT_EQ(arb.prioritize().left_duty, 0);
  EXPECT_EQ(arb.winner(), hm::kNoProcess);
  const uint8_t lo = arb.add("lo", 1);
  const uint8_t hi = arb.add("hi", 7);
  arb.set(lo, true, {10, 20});
  arb.set(hi, false, {30, 40});
  EXPECT_EQ(arb.prioritize().right_duty, 20);
  EXPECT_EQ(arb.winner(), lo);
  arb.set(hi, true, {30, 40});
  EXPECT_EQ(arb.prioritize().right_duty, 40);
  EXPECT_EQ(arb.winner(), hi);
  EXPECT_STREQ(arb.process(hi).name, "hi");
}

TEST(Arbiter, ClearInPlaceIsANewArbiter) {
  hm::Arbiter<2> arb;
  const uint8_t p = arb.add("p", 3);
  arb.set(p, true, {10, 20});
  arb.prioritize();
  ASSERT_EQ(arb.winner(), p);
  arb.clear();
  EXPECT_EQ(arb.count(), 0u);
  EXPECT_EQ(arb.winner(), hm::kNoProcess);
  EXPECT_EQ(arb.motors().left_duty, 0);
  EXPECT_EQ(arb.motors().right_duty, 0);
  // Room for two again, the old priority free to reuse, a new process disabled.
  EXPECT_EQ(arb.add("q", 3), 0u);
  EXPECT_EQ(arb.add("r", 4), 1u);
  EXPECT_FALSE(arb.process(0).enabled);
  EXPECT_EQ(arb.prioritize().left_duty, 0);
  EXPECT_EQ(arb.winner(), hm::kNoProcess);
}

TEST(ArbiterDeath, DuplicatePriorityAsserts) {
  hm::Arbiter<4> arb;
  arb.add("a", 3);
  EXPECT_DEATH(arb.add("b", 3), "HM_ASSERT failed: id 2562");  // 0x0A02
}

// ---------------------------------------------------------------- helpers

struct Rig {
  hm::BehaviourConfig cfg = hm::kDefaultBehaviourConfig;
  std::vector<uint16_t> range_mm;
  std::vector<int16_t> bearing_bam;
  hm::BehaviourInputs in{};
  hm::BehaviourState st{};
  hm::Arbiter<hm::kBehaviourCount> arb;

  Rig() {
    // Eight sonars at 45 degree steps, sonar 0 straight ahead, CCW.
    for (int i = 0; i < 8; ++i) {
      bearing_bam.push_back(static_cast<int16_t>(static_cast<uint16_t>(i * 8192)));
      range_mm.push_back(hm::kRangeNoEcho);
    }
    hm::behaviours_init(arb);
    hm::behaviour_state_reset(st);
    sync();
  }
  void sync() {
    in.range_mm = range_mm.data();
    in.bearing_bam = bearing_bam.data();
    in.sonar_count = static_cast<uint8_t>(range_mm.size());
  }
  MotorCmd step(DriveMode mode, uint32_t now_ms) {
    sync();
    hm::behaviours_step(cfg, in, now_ms, mode, st, arb);
    return arb.prioritize();
  }
  BehaviourId winner() const { return static_cast<BehaviourId>(arb.winner()); }
};

TEST(Behaviours, TableOrderAndPriorities) {
  // The table must be ordered by strictly decreasing priority (the documented ranking).
  for (uint8_t i = 1; i < hm::kBehaviourCount; ++i) {
    EXPECT_GT(hm::kBehaviourTable[i - 1].priority, hm::kBehaviourTable[i].priority) << int(i);
  }
  Rig r;
  EXPECT_STREQ(r.arb.process(static_cast<uint8_t>(BehaviourId::Collision)).name, "collide");
  EXPECT_STREQ(r.arb.process(static_cast<uint8_t>(BehaviourId::Stop)).name, "stop");
}

TEST(Behaviours, ModeMasks) {
  auto bit = [](BehaviourId b) { return 1u << static_cast<unsigned>(b); };
  EXPECT_EQ(hm::behaviour_mask(DriveMode::Stop), bit(BehaviourId::Stop));
  EXPECT_EQ(hm::behaviour_mask(DriveMode::Manual),
            bit(BehaviourId::Stop) | bit(BehaviourId::Collision) | bit(BehaviourId::Manual));
  EXPECT_EQ(hm::behaviour_mask(DriveMode::Goal),
            bit(BehaviourId::Stop) | bit(BehaviourId::Collision) | bit(BehaviourId::Avoid) |
                bit(BehaviourId::Goal));
  EXPECT_EQ(hm::behaviour_mask(DriveMode::Light),
            bit(BehaviourId::Stop) | bit(BehaviourId::Collision) | bit(BehaviourId::Avoid) |
                bit(BehaviourId::Light));
  EXPECT_EQ(hm::behaviour_mask(DriveMode::Explore),
            bit(BehaviourId::Stop) | bit(BehaviourId::Collision) | bit(BehaviourId::Avoid) |
                bit(BehaviourId::Wander));
  EXPECT_EQ(hm::behaviour_mask(static_cast<DriveMode>(77)), bit(BehaviourId::Stop));
}

TEST(Behaviours, StopModeStopsEvenWithManualCommand) {
  Rig r;
  r.in.manual = {200, 200};
  const MotorCmd m = r.step(DriveMode::Stop, 0);
  EXPECT_EQ(r.winner(), BehaviourId::Stop);
  EXPECT_EQ(m.left_duty, 0);
  EXPECT_EQ(m.right_duty, 0);
}

TEST(Behaviours, ManualPassesCommandThrough) {
  Rig r;
  r.in.manual = {120, -80};
  const MotorCmd m = r.step(DriveMode::Manual, 0);
  EXPECT_EQ(r.winner(), BehaviourId::Manual);
  EXPECT_EQ(m.left_duty, 120);
  EXPECT_EQ(m.right_duty, -80);
}

TEST(Behaviours, CollisionBacksOffThenTurnsAwayThenReleases) {
  Rig r;
  r.in.manual = {100, 100};
  r.range_mm[1] = 100;  // 45 deg left, inside the 60 deg bumper arc, closer than 150 mm
  MotorCmd m = r.step(DriveMode::Manual, 1000);
  EXPECT_EQ(r.winner(), BehaviourId::Collision);
  EXPECT_EQ(m.left_duty, -r.cfg.back_duty);
  EXPECT_EQ(m.right_duty, -r.cfg.back_duty);
  r.range_mm[1] = hm::kRangeNoEcho;  // obstacle gone: the manoeuvre still completes
  m = r.step(DriveMode::Manual, 1000u + r.cfg.back_ms - 1);
  EXPECT_EQ(m.left_duty, -r.cfg.back_duty);
  m = r.step(DriveMode::Manual, 1000u + r.cfg.back_ms);
  // Obstacle was on the left, so turn right (clockwise): left wheel forward, right backward.
  EXPECT_EQ(r.winner(), BehaviourId::Collision);
  EXPECT_EQ(m.left_duty, r.cfg.turn_duty);
  EXPECT_EQ(m.right_duty, -r.cfg.turn_duty);
  m = r.step(DriveMode::Manual, 1000u + r.cfg.back_ms + r.cfg.turn_ms - 1);
  EXPECT_EQ(r.winner(), BehaviourId::Collision);
  m = r.step(DriveMode::Manual, 1000u + r.cfg.back_ms + r.cfg.turn_ms);
  EXPECT_EQ(r.winner(), BehaviourId::Manual);
  EXPECT_EQ(m.left_duty, 100);
}

TEST(Behaviours, CollisionRightSideTurnsLeftAndIgnoresRearAndFar) {
  Rig r;
  r.range_mm[7] = 120;  // 45 deg right
  MotorCmd m = r.step(DriveMode::Manual, 0);
  m = r.step(DriveMode::Manual, r.cfg.back_ms);
  EXPECT_EQ(m.left_duty, -r.cfg.turn_duty);
  EXPECT_EQ(m.right_duty, r.cfg.turn_duty);

  Rig rear;
  rear.range_mm[4] = 50;   // straight behind: not a bumper hit
  rear.range_mm[2] = 50;   // 90 deg left: outside the 60 deg arc
  rear.range_mm[0] = 150;  // exactly at the threshold: not closer than 150
  rear.in.manual = {60, 60};
  rear.step(DriveMode::Manual, 0);
  EXPECT_EQ(rear.winner(), BehaviourId::Manual);
}

TEST(Behaviours, CollisionWithSomethingCloseBehindTurnsInsteadOfBackingOff) {
  // A hit ahead with a wall as close behind (a corner): backing off would touch it; the round
  // robot turns in place at once. A wall coming close behind while backing cuts the back-off.
  Rig r;
  r.range_mm[0] = 100;
  r.range_mm[5] = 120;  // 135 deg right, inside the rear sector (the bumper arc turned round)
  MotorCmd m = r.step(DriveMode::Manual, 0);
  EXPECT_EQ(r.winner(), BehaviourId::Collision);
  EXPECT_EQ(r.st.phase, hm::CollisionPhase::Turning);
  EXPECT_EQ(m.left_duty, -m.right_duty);
  EXPECT_NE(m.left_duty, 0);

  Rig b;
  b.range_mm[0] = 100;
  m = b.step(DriveMode::Manual, 0);
  EXPECT_EQ(m.left_duty, -b.cfg.back_duty);  // nothing behind: backs off
  b.range_mm[4] = 140;                       // straight behind, closer than collide_mm
  m = b.step(DriveMode::Manual, 100);
  EXPECT_EQ(b.st.phase, hm::CollisionPhase::Turning);
  EXPECT_EQ(m.left_duty, -m.right_duty);
  b.range_mm[4] = 150;  // at the threshold behind: not blocked, another hit backs off again
  b.step(DriveMode::Manual, 100u + b.cfg.turn_ms);
  m = b.step(DriveMode::Manual, 200u + b.cfg.turn_ms);
  EXPECT_EQ(m.left_duty, -b.cfg.back_duty);
}

TEST(Behaviours, CollisionTimingSurvivesClockWrap) {
  Rig r;
  r.range_mm[0] = 10;
  const uint32_t t0 = 0xFFFFFF00u;
  r.step(DriveMode::Manual, t0);
  r.step(DriveMode::Manual, t0 + r.cfg.back_ms);  // wraps past 0
  EXPECT_EQ(r.st.phase, hm::CollisionPhase::Turning);
}

TEST(Behaviours, AvoidVeersAwayFromNearerSide) {
  Rig r;
  r.in.goal_valid = true;
  r.in.goal_x_mm = 5000;
  r.range_mm[1] = 300;  // left-front obstacle in the avoidance band (150..450)
  MotorCmd m = r.step(DriveMode::Goal, 0);
  EXPECT_EQ(r.winner(), BehaviourId::Avoid);
  EXPECT_GT(m.left_duty, m.right_duty);  // turning right, away from it
  // Expected from the documented formula, computed in double: depth 150 of band 450.
  const double depth = 150, band = 450;
  const double base = r.cfg.cruise_duty - r.cfg.cruise_duty * depth / (2 * band);
  const double veer = -depth / band * 16384.0;  // right push 0, left push 150 -> negative turn
  const double turn = veer * r.cfg.steer_duty / 16384.0;
  EXPECT_NEAR(m.left_duty, base - turn, 2.01);  // three truncating divisions
  EXPECT_NEAR(m.right_duty, base + turn, 2.01);
}

TEST(Behaviours, AvoidFollowsVfhWhenGiven) {
  Rig r;
  r.range_mm[0] = 400;
  r.in.vfh_valid = true;
  r.in.heading_bam = 0;
  r.in.vfh_heading_bam = 4096;  // 22.5 deg left
  const MotorCmd m = r.step(DriveMode::Explore, 0);
  EXPECT_EQ(r.winner(), BehaviourId::Avoid);
  EXPECT_LT(m.left_duty, m.right_duty);
  EXPECT_NEAR(m.right_duty - m.left_duty, 2.0 * 4096 * r.cfg.steer_duty / 16384.0, 1.01);
}

TEST(Behaviours, GoalSeekStraightPivotSlowAndReached) {
  Rig r;
  r.in.goal_valid = true;
  r.in.goal_seq = 1;
  r.in.goal_x_mm = 1000;
  r.in.goal_y_mm = 0;
  MotorCmd m = r.step(DriveMode::Goal, 0);
  EXPECT_EQ(r.winner(), BehaviourId::Goal);
  EXPECT_EQ(m.left_duty, r.cfg.cruise_duty);
  EXPECT_EQ(m.right_duty, r.cfg.cruise_duty);

  r.in.goal_x_mm = 0;
  r.in.goal_y_mm = 1000;  // 90 deg left: pivot
  m = r.step(DriveMode::Goal, 10);
  EXPECT_EQ(m.left_duty, -r.cfg.turn_duty);
  EXPECT_EQ(m.right_duty, r.cfg.turn_duty);

  r.in.goal_x_mm = 150;  // 150 mm ahead: slowed to 150/300 of cruise
  r.in.goal_y_mm = 0;
  m = r.step(DriveMode::Goal, 20);
  EXPECT_EQ(m.left_duty, r.cfg.cruise_duty * 150 / 300);

  r.in.goal_x_mm = 40;  // inside reach: goal seeking idles and stays idle for this goal
  r.step(DriveMode::Goal, 30);
  EXPECT_EQ(r.winner(), BehaviourId::Stop);
  EXPECT_TRUE(r.st.goal_reached);
  r.in.goal_x_mm = 2000;
  r.step(DriveMode::Goal, 40);
  EXPECT_EQ(r.winner(), BehaviourId::Stop);
  r.in.goal_seq = 2;  // a new goal re-arms it
  r.step(DriveMode::Goal, 50);
  EXPECT_EQ(r.winner(), BehaviourId::Goal);
}

TEST(Behaviours, GoalSeekSteeringMatchesDoubleReference) {
  Rig r;
  r.in.goal_valid = true;
  std::mt19937 rng(7);
  for (int i = 0; i < 500; ++i) {
    r.in.x_mm = static_cast<int32_t>(rng() % 4000) - 2000;
    r.in.y_mm = static_cast<int32_t>(rng() % 4000) - 2000;
    r.in.heading_bam = static_cast<uint16_t>(rng());
    r.in.goal_x_mm = static_cast<int32_t>(rng() % 4000) - 2000;
    r.in.goal_y_mm = static_cast<int32_t>(rng() % 4000) - 2000;
    r.in.goal_seq = static_cast<uint8_t>(i);
    const MotorCmd m = r.step(DriveMode::Goal, 0);
    const double dx = r.in.goal_x_mm - r.in.x_mm, dy = r.in.goal_y_mm - r.in.y_mm;
    const double dist = std::hypot(dx, dy);
    if (dist <= r.cfg.goal_reach_mm + 1) continue;
    double err = std::atan2(dy, dx) - r.in.heading_bam * (2 * M_PI / 65536.0);
    err = std::remainder(err, 2 * M_PI);
    const double err_bam = err * 65536.0 / (2 * M_PI);
    if (std::fabs(std::fabs(err_bam) - r.cfg.goal_pivot_bam) < 40)
      continue;  // atan2 rounding at the edge
    if (std::fabs(err_bam) > r.cfg.goal_pivot_bam) {
      EXPECT_EQ(m.left_duty, err > 0 ? -r.cfg.turn_duty : r.cfg.turn_duty);
      continue;
    }
    const double base = dist < r.cfg.goal_slow_mm ? r.cfg.cruise_duty * dist / r.cfg.goal_slow_mm
                                                  : r.cfg.cruise_duty;
    const double turn = err_bam * r.cfg.steer_duty / 16384.0;
    EXPECT_NEAR(m.left_duty, base - turn, 2.0) << i;
    EXPECT_NEAR(m.right_duty, base + turn, 2.0) << i;
  }
}

TEST(Behaviours, LightFollowsBrighterSide) {
  Rig r;
  r.in.light_left_adc = 600;
  r.in.light_right_adc = 200;
  MotorCmd m = r.step(DriveMode::Light, 0);
  EXPECT_EQ(r.winner(), BehaviourId::Light);
  const double turn = r.cfg.light_steer_duty * (600.0 - 200.0) / 800.0;
  EXPECT_NEAR(m.left_duty, r.cfg.cruise_duty - turn, 1.0);
  EXPECT_NEAR(m.right_duty, r.cfg.cruise_duty + turn, 1.0);
  r.in.light_left_adc = 10;  // too dark on both sides: stop
  r.in.light_right_adc = 20;
  m = r.step(DriveMode::Light, 0);
  EXPECT_EQ(r.winner(), BehaviourId::Stop);
}

TEST(Behaviours, WanderCruisesOrFollowsVfh) {
  Rig r;
  MotorCmd m = r.step(DriveMode::Explore, 0);
  EXPECT_EQ(r.winner(), BehaviourId::Wander);
  EXPECT_EQ(m.left_duty, r.cfg.cruise_duty);
  EXPECT_EQ(m.right_duty, r.cfg.cruise_duty);
  r.in.vfh_valid = true;
  r.in.heading_bam = 1000;
  r.in.vfh_heading_bam = static_cast<uint16_t>(1000 - 8192);  // 45 deg right
  m = r.step(DriveMode::Explore, 0);
  EXPECT_GT(m.left_duty, m.right_duty);
}

TEST(Behaviours, MaskedCollisionIsReset) {
  Rig r;
  r.range_mm[0] = 50;
  r.step(DriveMode::Manual, 0);
  EXPECT_EQ(r.st.phase, hm::CollisionPhase::Backing);
  r.step(DriveMode::Stop, 1);
  EXPECT_EQ(r.st.phase, hm::CollisionPhase::Idle);
}

TEST(Behaviours, VelocityToDutyMatchesDoubleReference) {
  const hm::BehaviourConfig cfg = hm::kDefaultBehaviourConfig;
  std::mt19937 rng(3);
  for (int i = 0; i < 3000; ++i) {
    const int16_t v = static_cast<int16_t>(static_cast<int>(rng() % 1201) - 600);
    const int16_t w = static_cast<int16_t>(static_cast<int>(rng() % 8001) - 4000);
    const MotorCmd m = hm::velocity_to_duty(v, w, cfg);
    const double l = (v - w / 1000.0 * cfg.wheel_base_mm / 2) * 255.0 / cfg.full_speed_mm_s;
    const double rr = (v + w / 1000.0 * cfg.wheel_base_mm / 2) * 255.0 / cfg.full_speed_mm_s;
    EXPECT_NEAR(m.left_duty, std::clamp(l, -255.0, 255.0), 1.0) << v << " " << w;
    EXPECT_NEAR(m.right_duty, std::clamp(rr, -255.0, 255.0), 1.0) << v << " " << w;
  }
  hm::BehaviourConfig zero = cfg;
  zero.full_speed_mm_s = 0;
  EXPECT_EQ(hm::velocity_to_duty(100, 0, zero).left_duty, 0);
}

TEST(Behaviours, SteerDutyClampsEachWheel) {
  const MotorCmd m = hm::steer_duty(250, 16384, 100);
  EXPECT_EQ(m.left_duty, 150);
  EXPECT_EQ(m.right_duty, 255);
  const MotorCmd n = hm::steer_duty(-250, -32768, 100);
  EXPECT_EQ(n.left_duty, -50);
  EXPECT_EQ(n.right_duty, -255);
}

}  // namespace
