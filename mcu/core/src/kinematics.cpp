// Differential-drive kinematics (see hm/core/kinematics.hpp; derivations at the end).
#include "hm/core/kinematics.hpp"

#include "hm/core/assert.hpp"
#include "hm/core/util.hpp"

namespace hm {

namespace {

// HM_ASSERT ids of this file.
constexpr uint16_t kAssertStepRange = 0x0401;

// floor(v / 65536) for any int32 v, by unsigned arithmetic (no reliance on signed shifts).
int32_t floor_div_65536(int32_t v) {
  return static_cast<int32_t>((static_cast<uint32_t>(v) + 0x80000000u) >> 16) - 32768;
}

// v * (whole + frac / 65536) + *res / 65536, floored; the new 16-bit residue goes back to *res.
// Requires |v| <= 32767; the whole part is taken modulo 2^32 (callers stay far below for
// distances; headings wrap by design).
uint32_t scale_carry(int32_t v, uint32_t whole, uint16_t frac, uint16_t* res) {
  const int32_t f = v * static_cast<int32_t>(frac) + static_cast<int32_t>(*res);
  const int32_t q = floor_div_65536(f);
  *res = static_cast<uint16_t>(static_cast<uint32_t>(f));
  return static_cast<uint32_t>(v) * whole + static_cast<uint32_t>(q);
}

// sum * k / 65536 floored with residue, for |sum| <= 65535 and |k| <= 32767.
int32_t mul_carry(int32_t sum, int16_t k, uint16_t* res) {
  const int32_t f = sum * k + static_cast<int32_t>(*res);
  *res = static_cast<uint16_t>(static_cast<uint32_t>(f));
  return floor_div_65536(f);
}

int64_t div_round_i64(int64_t n, int64_t d) {  // d > 0
  return n >= 0 ? (n + d / 2) / d : -((-n + d / 2) / d);
}

int32_t sign_of(int32_t v) {
  return v > 0 ? 1 : (v < 0 ? -1 : 0);
}

}  // namespace

int32_t pose_x_mm(const Pose& p) {
  return round_shift_i32(p.x_mm_q8, 8);
}
int32_t pose_y_mm(const Pose& p) {
  return round_shift_i32(p.y_mm_q8, 8);
}

Odometry::Odometry(const OdometryParams& params)
    : p_(params),
      pose_{0, 0, 0},
      res_left_(0),
      res_right_(0),
      res_heading_(0),
      res_x_(0),
      res_y_(0) {}

void Odometry::set_pose(const Pose& pose) {
  pose_ = pose;
  res_left_ = res_right_ = res_heading_ = res_x_ = res_y_ = 0;
}

void Odometry::update(int32_t d_left, int32_t d_right) {
  HM_ASSERT(kAssertStepRange, abs32(d_left) <= 1048576 && abs32(d_right) <= 1048576);
  const int32_t m = p_.max_counts_per_step;
  const int32_t big = max_of(abs32(d_left), abs32(d_right));
  const int32_t n = (big + m - 1) / m;
  if (n <= 1) {
    step(d_left, d_right);
    return;
  }
  const int32_t part_left = d_left / n;
  const int32_t part_right = d_right / n;
  for (int32_t i = 1; i < n; ++i) step(part_left, part_right);
  step(d_left - part_left * (n - 1), d_right - part_right * (n - 1));
}

void Odometry::step(int32_t d_left, int32_t d_right) {
  const uint32_t dist_whole = p_.mm_q24_per_count >> 16;
  const uint16_t dist_frac = static_cast<uint16_t>(p_.mm_q24_per_count & 0xFFFFu);
  const int32_t dl_q8 =
      static_cast<int32_t>(scale_carry(d_left, dist_whole, dist_frac, &res_left_));
  const int32_t dr_q8 =
      static_cast<int32_t>(scale_carry(d_right, dist_whole, dist_frac, &res_right_));
  const int32_t dtheta_bam32 = static_cast<int32_t>(scale_carry(
      d_right - d_left, p_.bam32_per_diff_whole, p_.bam32_per_diff_frac, &res_heading_));
  const uint32_t mid_bam32 = pose_.heading_bam32 + static_cast<uint32_t>(dtheta_bam32 / 2);
  const bam16_t mid_bam = static_cast<bam16_t>((mid_bam32 + 0x8000u) >> 16);
  const int32_t sum_q8 = dl_q8 + dr_q8;  // 2 D in Q8 = D in Q9
  // D_q9 * cos_q15 is Q24 = Q8 * 2^16: floor-divide by 2^16 with the residue carried.
  pose_.x_mm_q8 = sat_add_i32(pose_.x_mm_q8, mul_carry(sum_q8, cos_q15(mid_bam), &res_x_));
  pose_.y_mm_q8 = sat_add_i32(pose_.y_mm_q8, mul_carry(sum_q8, sin_q15(mid_bam), &res_y_));
  pose_.heading_bam32 += static_cast<uint32_t>(dtheta_bam32);
}

WheelTarget straight_counts(const OdometryParams& p, int32_t distance_mm) {
  const int32_t c = static_cast<int32_t>(
      div_round_i64(static_cast<int64_t>(distance_mm) * (int64_t{1} << 24), p.mm_q24_per_count));
  return WheelTarget{c, c};
}

WheelTarget turn_counts(const OdometryParams& p, int32_t angle_bam) {
  // Each wheel travels half the count difference: diff * h = angle * 2^16 (bam32),
  // so per wheel c = angle * 2^15 / h, with h = whole + frac / 2^16.
  const int64_t h_q16 =
      (static_cast<int64_t>(p.bam32_per_diff_whole) << 16) + p.bam32_per_diff_frac;
  const int32_t c = static_cast<int32_t>(
      div_round_i64(static_cast<int64_t>(angle_bam) * (int64_t{1} << 31), h_q16));
  return WheelTarget{-c, c};
}

Status plan_goto(const OdometryParams& p, const Pose& from, const GotoTarget& target,
                 SegmentPlan* out) {
  out->count = 0;
  bam16_t facing = heading_bam(from);
  if (target.use_position) {
    const int32_t dx = target.x_mm - pose_x_mm(from);
    const int32_t dy = target.y_mm - pose_y_mm(from);
    if (abs32(dx) > 46340 || abs32(dy) > 46340) return Status::Invalid;
    const uint32_t d2 = static_cast<uint32_t>(dx * dx) + static_cast<uint32_t>(dy * dy);
    const int32_t dist_mm = isqrt_u32(d2);
    if (d2 != 0) {
      const bam16_t bearing = atan2_bam(dy, dx);
      const int16_t turn = bam_diff(bearing, facing);
      if (turn != 0) out->seg[out->count++] = turn_counts(p, turn);
      out->seg[out->count++] = straight_counts(p, dist_mm);
      facing = bearing;
    }
  }
  if (target.use_heading) {
    const int16_t turn = bam_diff(target.heading_bam, facing);
    if (turn != 0) out->seg[out->count++] = turn_counts(p, turn);
  }
  return Status::Ok;
}

MotionExecutor::MotionExecutor(const ExecutorConfig& cfg) : cfg_(cfg) {
  clear();
}

void MotionExecutor::clear() {
  head_ = 0;
  count_ = 0;
  state_ = MotionState::Idle;
  segment_started_ = false;
  pos_left_ = pos_right_ = 0;
  goal_left_ = goal_right_ = 0;
  start_left_ = start_right_ = 0;
  last_motion_ms_ = 0;
  timing_ = false;
}

Status MotionExecutor::push(const WheelTarget& t) {
  if (abs32(t.left) > 262143 || abs32(t.right) > 262143) return Status::Invalid;
  if (count_ >= kCapacity) return Status::Full;
  queue_[(head_ + count_) % kCapacity] = t;
  ++count_;
  if (state_ == MotionState::Idle) {
    // Wheels may have been moved by other means while idle: re-anchor the cumulative goals.
    goal_left_ = pos_left_;
    goal_right_ = pos_right_;
    state_ = MotionState::Running;
    timing_ = false;
  }
  return Status::Ok;
}

Status MotionExecutor::push_plan(const SegmentPlan& plan) {
  if (count_ + plan.count > kCapacity) return Status::Full;
  for (uint8_t i = 0; i < plan.count; ++i) {
    const Status s = push(plan.seg[i]);
    if (s != Status::Ok) return s;
  }
  return Status::Ok;
}

void MotionExecutor::resume() {
  if (state_ == MotionState::Stalled) {
    state_ = count_ > 0 ? MotionState::Running : MotionState::Idle;
    timing_ = false;
  }
}

void MotionExecutor::start_segment() {
  const WheelTarget& t = queue_[head_];
  goal_left_ += t.left;
  goal_right_ += t.right;
  start_left_ = pos_left_;
  start_right_ = pos_right_;
  segment_started_ = true;
}

MotorCommand MotionExecutor::step(const WheelCounts& delta, uint32_t now_ms) {
  pos_left_ += delta.left;
  pos_right_ += delta.right;
  const bool moved = delta.left != 0 || delta.right != 0;
  if (state_ != MotionState::Running) return MotorCommand{0, 0};
  if (!timing_ || moved) last_motion_ms_ = now_ms;
  timing_ = true;

  // Finish segments whose wheels are both at or past their goals (zero-length ones at once).
  for (;;) {
    if (!segment_started_) start_segment();
    const int32_t span_l = goal_left_ - start_left_;
    const int32_t span_r = goal_right_ - start_right_;
    const int32_t rem_l = (goal_left_ - pos_left_) * sign_of(span_l);
    const int32_t rem_r = (goal_right_ - pos_right_) * sign_of(span_r);
    if (rem_l > 0 || rem_r > 0) break;
    head_ = static_cast<uint8_t>((head_ + 1) % kCapacity);
    --count_;
    segment_started_ = false;
    if (count_ == 0) {
      state_ = MotionState::Idle;
      return MotorCommand{0, 0};
    }
  }
  if (cfg_.stall_ms != 0 && static_cast<uint32_t>(now_ms - last_motion_ms_) > cfg_.stall_ms) {
    state_ = MotionState::Stalled;
    return MotorCommand{0, 0};
  }

  const int32_t span_l = goal_left_ - start_left_;
  const int32_t span_r = goal_right_ - start_right_;
  const int32_t abs_l = abs32(span_l);
  const int32_t abs_r = abs32(span_r);
  const int32_t span_max = max_of(abs_l, abs_r);
  const int32_t prog_l = (pos_left_ - start_left_) * sign_of(span_l);
  const int32_t prog_r = (pos_right_ - start_right_) * sign_of(span_r);
  const int32_t rem_l = abs_l - prog_l;
  const int32_t rem_r = abs_r - prog_r;

  // Progress fractions in Q12; error in counts of the longer span (positive: right lags).
  const int32_t frac_l =
      abs_l == 0 ? 4096 : clamp<int32_t>(prog_l, -abs_l, 2 * abs_l) * 4096 / abs_l;
  const int32_t frac_r =
      abs_r == 0 ? 4096 : clamp<int32_t>(prog_r, -abs_r, 2 * abs_r) * 4096 / abs_r;
  const int32_t err_counts =
      clamp<int32_t>(clamp<int32_t>(frac_l - frac_r, -4096, 4096) * span_max / 4096, -4096, 4096);
  const int32_t corr =
      clamp<int32_t>(err_counts * cfg_.ratio_gain_q8 / 256, -cfg_.cruise_duty, cfg_.cruise_duty);

  // Base duty ramps down over the last slow_down_counts of the longer remaining wheel.
  const int32_t rem_max = max_of(rem_l, rem_r);
  int32_t base = cfg_.cruise_duty;
  if (cfg_.slow_down_counts != 0 && rem_max < cfg_.slow_down_counts) {
    base = cfg_.min_duty + (cfg_.cruise_duty - cfg_.min_duty) * rem_max / cfg_.slow_down_counts;
  }
  const int32_t want_l = span_max == 0 ? 0 : base * abs_l / span_max - corr;
  const int32_t want_r = span_max == 0 ? 0 : base * abs_r / span_max + corr;
  const int32_t coast_l = clamp<int32_t>(abs32(delta.left), 0, 4096) * cfg_.coast_q8 / 256;
  const int32_t coast_r = clamp<int32_t>(abs32(delta.right), 0, 4096) * cfg_.coast_q8 / 256;
  const int32_t duty_l = rem_l > coast_l ? clamp<int32_t>(want_l, cfg_.min_duty, 255) : 0;
  const int32_t duty_r = rem_r > coast_r ? clamp<int32_t>(want_r, cfg_.min_duty, 255) : 0;
  return MotorCommand{static_cast<int16_t>(duty_l * sign_of(span_l)),
                      static_cast<int16_t>(duty_r * sign_of(span_r))};
}

}  // namespace hm

// Derivations.
//
// Distance per count: a wheel revolution is pi * D and takes counts_per_motor_rev * gear_num /
// gear_den counts, so mm_q24 = pi_q24 * D_um * gear_den / (1000 * counts * gear_num).
// Heading per count of (right - left): dtheta = (DR - DL) / base rad = diff * mm_per_count / base,
// in bam32 (2^32 per 2 pi): diff * mm_per_count * 2^32 / (2 pi base_mm); stored as whole bam32
// plus a 16-bit fraction, so one step is exact modulo 2^32 with its residue carried.
// Positions: D = (DR + DL) / 2; x += D cos(theta + dtheta / 2). With DR, DL in Q8 mm their sum is
// D in Q9; times cos in Q15 gives Q24 = x_q8 * 2^16, floor-divided with its residue carried.
// Bounds: steps are split so that each wheel moves <= 126 mm and <= 16383 counts per step, so
// |sum_q8| <= 64512, |sum_q8 * cos_q15| + 65535 < 2^31 and |diff * frac| + 65535 < 2^31.
// Executor: a wheel's target is cumulative (goal += segment), so a segment's span is measured
// from where the wheel really is and overshoot of one segment shortens the next.
