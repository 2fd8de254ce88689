// Kinematics (hm/core/kinematics.hpp) against double-precision references: constants, odometry
// over long random drives, inverse kinematics, and the closed-loop executor on a simple motor
// model written here (first-order wheel speed, deadband, unequal motors).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>

#include "hm/core/kinematics.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

// 69 mm wheels, 150 mm base, 12-line quadrature encoder (48 counts x4) on a 30:1 gearbox.
constexpr hm::DriveGeometry kQuad{69000, 150000, 48, 30, 1};
// HandyBoard-style: 81.6 mm LEGO wheel, 8-slot single-channel encoder on a 5:3 gear (both edges:
// 16 counts per encoder revolution), 120 mm base.
constexpr hm::DriveGeometry kLego{81600, 120000, 16, 5, 3};

constexpr hm::OdometryParams kQuadParams = hm::make_odometry_params(kQuad);

double mm_per_count(const hm::DriveGeometry& g) {
  return kPi * g.wheel_diameter_um / 1000.0 /
         (g.counts_per_motor_rev * double(g.gear_num) / g.gear_den);
}
double wrap_pi(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}
double heading_rad(const hm::Pose& p) {
  return p.heading_bam32 * (2 * kPi / 4294967296.0);
}

TEST(OdometryParams, MatchDoubleGeometry) {
  for (const hm::DriveGeometry& g : {kQuad, kLego}) {
    const hm::OdometryParams p = hm::make_odometry_params(g);
    const double dpc = mm_per_count(g);
    EXPECT_NEAR(p.mm_q24_per_count / 16777216.0, dpc,
                0.5 / 16777216.0 + dpc * 1e-8);  // rounded; pi in Q24
    const double dpc_q = p.mm_q24_per_count / 16777216.0;
    const double h_bam32 = dpc_q / (g.wheel_base_um / 1000.0) / (2 * kPi) * 4294967296.0;
    const double h = p.bam32_per_diff_whole + p.bam32_per_diff_frac / 65536.0;
    EXPECT_NEAR(h, h_bam32, h_bam32 * 1e-8);
    EXPECT_LE(p.max_counts_per_step * dpc, 126.0);
  }
}

struct DriveErrors {
  double worst_pos_mm = 0, mean_pos_mm = 0, worst_heading_deg = 0, travel_m = 0;
};

// Random drive of `steps` encoder updates, compared with the same midpoint integration in
// double precision using the same quantised distance per count.
DriveErrors random_drive(const hm::DriveGeometry& g, int steps, int lo, int hi, uint32_t seed) {
  const hm::OdometryParams p = hm::make_odometry_params(g);
  const double dpc = p.mm_q24_per_count / 16777216.0;
  const double base = g.wheel_base_um / 1000.0;
  hm::Odometry odo(p);
  const hm::Pose start{static_cast<int32_t>(1234.5 * 256), static_cast<int32_t>(-987.25 * 256),
                       0x12345678u};
  odo.set_pose(start);
  double x = start.x_mm_q8 / 256.0, y = start.y_mm_q8 / 256.0, th = heading_rad(start);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> dist(lo, hi);
  DriveErrors e;
  double sum = 0;
  for (int i = 0; i < steps; ++i) {
    // Mostly forward arcs, some spins and reverses.
    int dl = dist(rng), dr = dist(rng);
    const int mode = i / 500 % 4;
    if (mode == 1) dl = -dl;  // spin / tight turns
    if (mode == 3) {
      dl = -dl;
      dr = -dr;
    }  // reverse
    odo.update(dl, dr);
    const double DL = dl * dpc, DR = dr * dpc;
    const double D = (DR + DL) / 2, dth = (DR - DL) / base;
    x += D * std::cos(th + dth / 2);
    y += D * std::sin(th + dth / 2);
    th += dth;
    e.travel_m += std::fabs(D) / 1000.0;
    const hm::Pose q = odo.pose();
    const double err = std::hypot(q.x_mm_q8 / 256.0 - x, q.y_mm_q8 / 256.0 - y);
    e.worst_pos_mm = std::max(e.worst_pos_mm, err);
    sum += err;
    e.worst_heading_deg =
        std::max(e.worst_heading_deg, std::fabs(wrap_pi(heading_rad(q) - th)) * 180 / kPi);
  }
  e.mean_pos_mm = sum / steps;
  return e;
}

TEST(Odometry, MatchesDoubleReferenceOnLongRandomDrives) {
  const DriveErrors q = random_drive(kQuad, 100000, 0, 40, 1);
  std::printf(
      "quadrature 100k steps, %.1f m: worst %.3f mm, mean %.3f mm, heading worst %.5f deg\n",
      q.travel_m, q.worst_pos_mm, q.mean_pos_mm, q.worst_heading_deg);
  EXPECT_LT(q.worst_pos_mm, 2.0);
  EXPECT_LT(q.mean_pos_mm, 1.0);
  EXPECT_LT(q.worst_heading_deg, 0.001);
  const DriveErrors big = random_drive(kQuad, 100000, 0, 400, 3);
  std::printf(
      "quadrature 100k steps of up to 400 counts, %.1f m: worst %.3f mm, mean %.3f mm, heading "
      "worst %.5f deg\n",
      big.travel_m, big.worst_pos_mm, big.mean_pos_mm, big.worst_heading_deg);
  EXPECT_LT(big.worst_pos_mm, 5.0);
  EXPECT_LT(big.worst_heading_deg, 0.001);
  const DriveErrors l = random_drive(kLego, 100000, 0, 3, 2);
  std::printf(
      "single-channel 100k steps, %.1f m: worst %.3f mm, mean %.3f mm, heading worst %.5f deg\n",
      l.travel_m, l.worst_pos_mm, l.mean_pos_mm, l.worst_heading_deg);
  EXPECT_LT(l.worst_pos_mm, 5.0);
  EXPECT_LT(l.worst_heading_deg, 0.001);
}

TEST(Odometry, LargeUpdatesAreSplitAndStillExact) {
  hm::Odometry a(kQuadParams), b(kQuadParams);
  a.update(30000, 30000);  // 4.5 m straight in one update
  for (int i = 0; i < 300; ++i) b.update(100, 100);
  EXPECT_EQ(a.pose().x_mm_q8, b.pose().x_mm_q8);
  EXPECT_EQ(a.pose().y_mm_q8, b.pose().y_mm_q8);
  // cos_q15(0) is 32767 / 32768: the documented 3.1e-5 scale error along the axes.
  EXPECT_NEAR(a.pose().x_mm_q8 / 256.0,
              30000.0 * kQuadParams.mm_q24_per_count / 16777216.0 * 32767.0 / 32768.0, 0.01);
  // A spin of 3 full turns in one update.
  hm::Odometry s(kQuadParams);
  const hm::WheelTarget t = hm::turn_counts(kQuadParams, 3 * 65536);
  s.update(t.left, t.right);
  EXPECT_NEAR(static_cast<int32_t>(s.pose().heading_bam32) / 4294967296.0 * 360.0, 0.0, 0.1);
  EXPECT_NEAR(s.pose().x_mm_q8 / 256.0, 0.0, 0.01);
}

TEST(InverseKinematics, StraightAndTurnCountsMatchDouble) {
  const double dpc = mm_per_count(kQuad);
  for (int32_t mm : {914, -914, 1, 0, 100000}) {
    const hm::WheelTarget t = hm::straight_counts(kQuadParams, mm);
    EXPECT_EQ(t.left, std::lround(mm / dpc)) << mm;
    EXPECT_EQ(t.right, t.left);
  }
  for (int32_t deg : {90, -90, 45, 180, 360, 1}) {
    const hm::WheelTarget t = hm::turn_counts(
        kQuadParams, hm::bam_from_deg(deg) + (deg == 360 ? 65536 : 0) - (deg < 0 ? 65536 : 0));
    const double wheel_mm = deg * kPi / 180.0 * 75.0;
    EXPECT_NEAR(t.right, wheel_mm / dpc, 0.5 + 1e-6) << deg;
    EXPECT_EQ(t.left, -t.right);
  }
}

TEST(InverseKinematics, PlanGotoTurnsDrivesAndTurns) {
  hm::Pose from{0, 0, 0};
  hm::SegmentPlan plan;
  ASSERT_EQ(hm::plan_goto(kQuadParams, from,
                          hm::GotoTarget{1000, 1000, hm::bam_from_deg(180), true, true}, &plan),
            hm::Status::Ok);
  ASSERT_EQ(plan.count, 3);
  const double dpc = mm_per_count(kQuad);
  EXPECT_NEAR(plan.seg[0].right, 45 * kPi / 180 * 75 / dpc, 2);
  EXPECT_NEAR(plan.seg[1].left, std::sqrt(2.0) * 1000 / dpc, 8);  // isqrt: whole mm
  EXPECT_NEAR(plan.seg[2].right, 135 * kPi / 180 * 75 / dpc, 2);
  // Driving the plan's counts exactly reaches the target.
  hm::Odometry odo(kQuadParams);
  for (uint8_t i = 0; i < plan.count; ++i) {
    int32_t l = plan.seg[i].left, r = plan.seg[i].right;
    while (l != 0 || r != 0) {
      const int32_t sl = std::clamp(l, -7, 7), sr = std::clamp(r, -7, 7);
      odo.update(sl, sr);
      l -= sl;
      r -= sr;
    }
  }
  EXPECT_NEAR(hm::pose_x_mm(odo.pose()), 1000, 2);
  EXPECT_NEAR(hm::pose_y_mm(odo.pose()), 1000, 2);
  EXPECT_NEAR(hm::bam_diff(hm::heading_bam(odo.pose()), hm::bam_from_deg(180)), 0, 40);  // 0.2 deg
  // Heading-only and position-only targets; an out-of-range target.
  ASSERT_EQ(hm::plan_goto(kQuadParams, from,
                          hm::GotoTarget{0, 0, hm::bam_from_deg(90), false, true}, &plan),
            hm::Status::Ok);
  EXPECT_EQ(plan.count, 1);
  ASSERT_EQ(hm::plan_goto(kQuadParams, from, hm::GotoTarget{500, 0, 0, true, false}, &plan),
            hm::Status::Ok);
  EXPECT_EQ(plan.count, 1);  // already facing +x: straight only
  EXPECT_EQ(hm::plan_goto(kQuadParams, from, hm::GotoTarget{50000, 0, 0, true, false}, &plan),
            hm::Status::Invalid);
  EXPECT_EQ(plan.count, 0);
}

// Two DC motors: steady speed gain * duty counts/s above a deadband, first-order lag.
struct MotorModel {
  double gain_left = 4.0, gain_right = 3.4;  // counts/s per duty unit: right motor 15 % weaker
  double tau_s = 0.05, deadband = 25;
  double v_left = 0, v_right = 0, pos_left = 0, pos_right = 0;
  int64_t counts_left = 0, counts_right = 0;
  bool blocked = false;

  hm::WheelCounts step(const hm::MotorCommand& cmd, double dt) {
    auto target = [&](int16_t duty, double gain) {
      return std::abs(duty) < deadband ? 0.0 : gain * duty;
    };
    v_left += (target(cmd.left_duty, gain_left) - v_left) * dt / tau_s;
    v_right += (target(cmd.right_duty, gain_right) - v_right) * dt / tau_s;
    if (blocked) v_left = v_right = 0;
    pos_left += v_left * dt;
    pos_right += v_right * dt;
    const int64_t cl = static_cast<int64_t>(std::floor(pos_left));
    const int64_t cr = static_cast<int64_t>(std::floor(pos_right));
    const hm::WheelCounts d{static_cast<int32_t>(cl - counts_left),
                            static_cast<int32_t>(cr - counts_right)};
    counts_left = cl;
    counts_right = cr;
    return d;
  }
};

// Coasting: the model's wheels roll on for tau / dt = 5 ticks of their speed after power-off.
constexpr hm::ExecutorConfig kExec{200, 40, 8 * 256, 200, 500, 5 * 256};
constexpr hm::ExecutorConfig kExecNoCoast{200, 40, 8 * 256, 200, 500, 0};

// Runs the executor with the motor model at 100 Hz until idle (or max_s); returns ticks used.
int run_closed_loop(hm::MotionExecutor& ex, MotorModel& m, hm::Odometry& odo, double max_s,
                    const hm::WheelTarget* extra = nullptr, int n_extra = 0,
                    int* max_ratio_err = nullptr) {
  hm::MotorCommand cmd{0, 0};
  int next_extra = 0;
  for (int tick = 0; tick < max_s * 100; ++tick) {
    while (next_extra < n_extra && ex.pending() < hm::MotionExecutor::kCapacity)
      ex.push(extra[next_extra++]);
    const hm::WheelCounts d = m.step(cmd, 0.01);
    odo.update(d.left, d.right);
    cmd = ex.step(d, static_cast<uint32_t>(tick * 10));
    if (max_ratio_err != nullptr) {
      *max_ratio_err = std::max<int>(
          *max_ratio_err,
          static_cast<int>(std::llabs(std::llabs(m.counts_left) - std::llabs(m.counts_right))));
    }
    if (ex.state() != hm::MotionState::Running && next_extra == n_extra &&
        std::fabs(m.v_left) + std::fabs(m.v_right) < 1e-3) {
      return tick;
    }
  }
  return -1;
}

TEST(MotionExecutor, StraightSegmentKeepsWheelsTogetherDespiteUnequalMotors) {
  hm::MotionExecutor ex(kExec);
  MotorModel m;
  hm::Odometry odo(kQuadParams);
  ASSERT_EQ(ex.push(hm::straight_counts(kQuadParams, 914)), hm::Status::Ok);
  int worst_split = 0;
  ASSERT_GT(run_closed_loop(ex, m, odo, 20, nullptr, 0, &worst_split), 0);
  const int32_t target = hm::straight_counts(kQuadParams, 914).left;
  EXPECT_NEAR(static_cast<double>(m.counts_left), target, 15);
  EXPECT_NEAR(static_cast<double>(m.counts_right), target, 15);
  EXPECT_LT(worst_split, 40);  // wheels never more than 40 counts (6 mm) apart
  EXPECT_NEAR(hm::pose_x_mm(odo.pose()), 914, 3);
  EXPECT_NEAR(hm::pose_y_mm(odo.pose()), 0, 5);
}

TEST(MotionExecutor, GotoTargetsReachedInClosedLoop) {
  const hm::GotoTarget targets[] = {{600, 400, 0, true, false},
                                    {-300, 800, hm::bam_from_deg(270), true, true},
                                    {0, 0, 0, true, true},
                                    {0, 0, hm::bam_from_deg(135), false, true}};
  hm::MotionExecutor ex(kExec);
  MotorModel m;
  hm::Odometry odo(kQuadParams);
  for (const hm::GotoTarget& t : targets) {
    hm::SegmentPlan plan;
    ASSERT_EQ(hm::plan_goto(kQuadParams, odo.pose(), t, &plan), hm::Status::Ok);
    ex.clear();
    ASSERT_EQ(ex.push_plan(plan), hm::Status::Ok);
    ASSERT_GT(run_closed_loop(ex, m, odo, 30), 0);
    if (t.use_position) {
      EXPECT_NEAR(hm::pose_x_mm(odo.pose()), t.x_mm, 15) << t.x_mm << "," << t.y_mm;
      EXPECT_NEAR(hm::pose_y_mm(odo.pose()), t.y_mm, 15) << t.x_mm << "," << t.y_mm;
    }
    if (t.use_heading) {
      EXPECT_NEAR(hm::bam_diff(hm::heading_bam(odo.pose()), t.heading_bam), 0, 550);  // 3 deg
    }
  }
}

TEST(MotionExecutor, LabSquareReturnsToStartWithoutSlip) {
  // Forward 36 in (914 mm), turn 90 deg left, four times; the executor queues 4 segments, the
  // rest are pushed as room frees up.
  hm::WheelTarget segs[8];
  for (int i = 0; i < 4; ++i) {
    segs[2 * i] = hm::straight_counts(kQuadParams, 914);
    segs[2 * i + 1] = hm::turn_counts(kQuadParams, 16384);
  }
  for (const hm::ExecutorConfig& cfg : {kExec, kExecNoCoast}) {
    hm::MotionExecutor ex(cfg);
    MotorModel m;
    hm::Odometry odo(kQuadParams);
    ASSERT_GT(run_closed_loop(ex, m, odo, 120, segs, 8), 0);
    const double err_mm = std::hypot(hm::pose_x_mm(odo.pose()), hm::pose_y_mm(odo.pose()));
    const double err_deg = hm::bam_diff(hm::heading_bam(odo.pose()), 0) * 360.0 / 65536.0;
    std::printf("square (coast_q8 %u): end %d, %d mm (%.1f mm), heading %.2f deg\n", cfg.coast_q8,
                hm::pose_x_mm(odo.pose()), hm::pose_y_mm(odo.pose()), err_mm, err_deg);
    EXPECT_LT(err_mm, cfg.coast_q8 != 0 ? 5.0 : 20.0);
    EXPECT_LT(std::fabs(err_deg), cfg.coast_q8 != 0 ? 0.5 : 2.0);
  }
}

TEST(MotionExecutor, PushWhileIdleStartsFromWhereTheWheelsAre) {
  hm::MotionExecutor ex(kExecNoCoast);
  ex.step({500, -300}, 0);  // moved by someone else while idle
  ASSERT_EQ(ex.push({100, 100}), hm::Status::Ok);
  // Ideal wheels: 5 counts per tick while driven forward.
  hm::MotorCommand c{0, 0};
  int32_t left = 0, right = 0;
  for (uint32_t t = 10; t < 5000 && ex.state() == hm::MotionState::Running; t += 10) {
    const hm::WheelCounts d{c.left_duty > 0 ? 5 : 0, c.right_duty > 0 ? 5 : 0};
    left += d.left;
    right += d.right;
    c = ex.step(d, t);
    EXPECT_GE(c.left_duty, 0);
    EXPECT_GE(c.right_duty, 0);
  }
  EXPECT_EQ(ex.state(), hm::MotionState::Idle);
  EXPECT_EQ(left, 100);
  EXPECT_EQ(right, 100);
}

TEST(MotionExecutor, StallStopsTheMotors) {
  hm::MotionExecutor ex(kExec);
  MotorModel m;
  m.blocked = true;
  ex.push(hm::straight_counts(kQuadParams, 500));
  hm::MotorCommand cmd{0, 0};
  uint32_t t = 0;
  for (; t < 2000 && ex.state() == hm::MotionState::Running; t += 10)
    cmd = ex.step(m.step(cmd, 0.01), t);
  EXPECT_EQ(ex.state(), hm::MotionState::Stalled);
  EXPECT_GE(t, 500u);
  EXPECT_LE(t, 530u);
  EXPECT_EQ(cmd.left_duty, 0);
  EXPECT_EQ(ex.pending(), 1);
  ex.resume();
  EXPECT_EQ(ex.state(), hm::MotionState::Running);
}

TEST(MotionExecutor, QueueCapacityAndInvalidSegments) {
  hm::MotionExecutor ex(kExec);
  for (int i = 0; i < hm::MotionExecutor::kCapacity; ++i)
    EXPECT_EQ(ex.push({100, 100}), hm::Status::Ok);
  EXPECT_EQ(ex.push({100, 100}), hm::Status::Full);
  ex.clear();
  EXPECT_EQ(ex.push({300000, 0}), hm::Status::Invalid);
  EXPECT_EQ(ex.state(), hm::MotionState::Idle);
  EXPECT_EQ(ex.push({0, 0}), hm::Status::Ok);  // zero-length segment finishes at once
  const hm::MotorCommand c = ex.step({0, 0}, 0);
  EXPECT_EQ(c.left_duty, 0);
  EXPECT_EQ(ex.state(), hm::MotionState::Idle);
}

}  // namespace
