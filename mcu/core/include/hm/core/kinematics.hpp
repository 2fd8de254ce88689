/// @file
/// Differential-drive kinematics in fixed point: forward kinematics (odometry from encoder
/// counts, midpoint-heading integration), inverse kinematics (wheel counts for a turn-in-place
/// plus straight segment toward a target pose) and a closed-loop segment executor that holds the
/// wheel-count ratio with a proportional law. No clock, no I/O: counts and time are arguments.
///
/// Formats: positions x_mm_q8 / y_mm_q8 (int32, 1/256 mm, +-8388 m); heading_bam32 (uint32,
/// 2^32 = one turn, CCW from +x, wraps); distance per count mm_q24_per_count (uint32, 2^-24 mm).
///
/// Accuracy of Odometry::update against the same midpoint integration in double precision with
/// the same (quantised) distance per count (tests/motion/kinematics_test.cpp,
/// Odometry.MatchesDoubleReferenceOnLongRandomDrives, 100k random steps each):
/// - 69 mm wheels, 150 mm base, 1440 counts/rev, steps 0..40 counts (251 m): worst 0.066 mm,
///   mean 0.035 mm, heading worst 0.00002 deg;
/// - same, steps 0..400 counts (2515 m): worst 0.57 mm, mean 0.27 mm, heading 0.00015 deg;
/// - 81.6 mm wheels, 120 mm base, 26.7 counts/rev, steps 0..3 (1231 m): worst 0.28 mm,
///   mean 0.13 mm, heading 0.00002 deg.
/// Systematic limits: the sin/cos argument is the heading rounded to 16 bits (+-0.0027 deg) and
/// sin/cos peak at 32767/32768, so a long straight drive can be short by 3.1e-5 and drift
/// sideways by 4.8e-5 of its length. The distance per count is rounded to 2^-25 mm.
#pragma once
#include <stdint.h>

#include "hm/core/encoder.hpp"
#include "hm/core/fixed.hpp"
#include "hm/core/status.hpp"

namespace hm {

/// Mechanical description of a differential drive.
struct DriveGeometry {
  uint32_t wheel_diameter_um;     ///< wheel diameter, 1000..1000000 um
  uint32_t wheel_base_um;         ///< distance between the wheels' contact lines, 20000..2000000 um
  uint16_t counts_per_motor_rev;  ///< encoder counts per motor-shaft revolution as decoded (x4 for
                                  ///< quadrature)
  uint16_t gear_num;              ///< motor revolutions per wheel revolution = gear_num / gear_den
  uint16_t gear_den;
};

/// Derived constants; build them once with make_odometry_params() (constexpr: use a constexpr
/// variable so that the 64-bit arithmetic happens at compile time).
struct OdometryParams {
  uint32_t mm_q24_per_count;      ///< wheel travel per count, 2^-24 mm (valid up to 64 mm/count)
  uint32_t bam32_per_diff_whole;  ///< heading change per count of (right - left), whole bam32 ...
  uint16_t bam32_per_diff_frac;   ///< ... plus this many 2^-16 bam32
  uint16_t max_counts_per_step;   ///< larger updates are split (keeps every product in 32 bits)
};

namespace detail {
constexpr uint64_t kPiQ24 = 52707179u;            // pi * 2^24, rounded
constexpr uint64_t kInv2PiQ40 = 174992710548ull;  // 2^40 / (2 pi), rounded
constexpr uint64_t div_round_u64(uint64_t n, uint64_t d) {
  return (n + d / 2u) / d;
}
}  // namespace detail

/// Constants for @p g. Distance per count = pi * D / (counts_per_motor_rev * gear_num / gear_den).
constexpr OdometryParams make_odometry_params(const DriveGeometry& g) {
  const uint64_t mm_q24 =
      detail::div_round_u64(detail::kPiQ24 * g.wheel_diameter_um * g.gear_den,
                            uint64_t{1000} * g.counts_per_motor_rev * g.gear_num);
  // heading per count difference in Q16 bam32: mm_q24 * 2^24 / (2 pi base_mm)
  const uint64_t g_q = detail::div_round_u64(detail::kInv2PiQ40 * 1000u, g.wheel_base_um);
  const uint64_t h_q16 = mm_q24 * (g_q >> 16) + ((mm_q24 * (g_q & 0xFFFFu) + 0x8000u) >> 16);
  const uint64_t max_counts = (uint64_t{126} << 24) / (mm_q24 == 0 ? 1 : mm_q24);
  return OdometryParams{
      static_cast<uint32_t>(mm_q24), static_cast<uint32_t>(h_q16 >> 16),
      static_cast<uint16_t>(h_q16 & 0xFFFFu),
      static_cast<uint16_t>(max_counts > 16383u ? 16383u : (max_counts == 0 ? 1u : max_counts))};
}

/// Robot pose in the world frame.
struct Pose {
  int32_t x_mm_q8;         ///< x in 1/256 mm
  int32_t y_mm_q8;         ///< y in 1/256 mm
  uint32_t heading_bam32;  ///< heading, 2^32 = one turn, CCW from +x
};

/// Heading of @p p rounded to a 16-bit binary angle.
constexpr bam16_t heading_bam(const Pose& p) {
  return static_cast<bam16_t>((p.heading_bam32 + 0x8000u) >> 16);
}
/// x of @p p in whole mm, rounded half away from zero.
int32_t pose_x_mm(const Pose& p);
/// y of @p p in whole mm, rounded half away from zero.
int32_t pose_y_mm(const Pose& p);

/// Forward kinematics: integrates wheel count changes into a pose. Each step uses
/// D = (DR + DL) / 2, dtheta = (DR - DL) / base and moves along the midpoint heading
/// theta + dtheta / 2. All rounding residues are carried to the next step, so totals are exact
/// apart from the sin/cos quantisation.
class Odometry {
 public:
  explicit Odometry(const OdometryParams& params);

  /// Replaces the pose (e.g. a landmark or bridge correction); clears the carried residues.
  void set_pose(const Pose& pose);
  /// Current pose.
  const Pose& pose() const { return pose_; }

  /// Adds a step of @p d_left / @p d_right counts (signed, |d| <= 1048576; larger is an
  /// HM_ASSERT). Steps larger than max_counts_per_step are split into equal parts.
  void update(int32_t d_left, int32_t d_right);

 private:
  void step(int32_t d_left, int32_t d_right);
  OdometryParams p_;
  Pose pose_;
  uint16_t res_left_, res_right_, res_heading_, res_x_, res_y_;
};

/// Target wheel travel of one segment, in signed counts (positive = wheel forward).
struct WheelTarget {
  int32_t left;
  int32_t right;
};

/// Wheel counts to drive straight by @p distance_mm (negative: backward), |distance| <= 100 m.
WheelTarget straight_counts(const OdometryParams& p, int32_t distance_mm);

/// Wheel counts to turn in place by @p angle_bam (bam16 units, 16384 = 90 deg, CCW positive;
/// |angle| <= 2^20, i.e. 16 turns): left wheel backward, right forward for CCW.
WheelTarget turn_counts(const OdometryParams& p, int32_t angle_bam);

/// Target of a goto: position and/or final heading.
struct GotoTarget {
  int32_t x_mm;
  int32_t y_mm;
  bam16_t heading_bam;
  bool use_position;  ///< false: only turn to heading_bam
  bool use_heading;   ///< false: stop facing the direction of travel
};

/// Up to three segments: turn toward the target, straight, turn to the final heading.
struct SegmentPlan {
  WheelTarget seg[3];
  uint8_t count;
};

/// Inverse kinematics from @p from to @p target into @p out (turns take the shorter way).
/// Position targets closer than 1 mm skip the first turn and the straight. Returns
/// Status::Invalid (out->count = 0) when |dx| or |dy| exceeds 46340 mm.
Status plan_goto(const OdometryParams& p, const Pose& from, const GotoTarget& target,
                 SegmentPlan* out);

/// Motor duties for one control tick (signed, as hal::motor_set takes them).
struct MotorCommand {
  int16_t left_duty;
  int16_t right_duty;
};

/// Tuning of MotionExecutor.
struct ExecutorConfig {
  int16_t cruise_duty;    ///< duty of the faster wheel away from the target, 1..255
  int16_t min_duty;       ///< smallest duty that still moves a wheel, 0..cruise_duty
  int16_t ratio_gain_q8;  ///< duty change per count of ratio error, Q8 (256 = 1 duty/count)
  uint16_t
      slow_down_counts;  ///< ramp from cruise to min duty over this many counts before the target
  uint16_t stall_ms;     ///< no count change for this long while running: Stalled (0 = never)
  uint16_t coast_q8;     ///< a wheel is switched off when its remaining counts are at most
                         ///< this many ticks' worth (Q8) of its last tick's counts: the
                         ///< momentum carries it to the target (0 = switch off at the target)
};

/// State of the executor.
enum class MotionState : uint8_t {
  Idle = 0,     ///< nothing queued
  Running = 1,  ///< executing a segment
  Stalled = 2,  ///< wheels did not move for stall_ms; motors off, queue kept (clear() or resume())
};

/// Closed-loop execution of queued segments. Wheel positions are tracked cumulatively, so the
/// overshoot of one segment is taken off the next and a chain of segments (pushed before the
/// queue runs empty) ends with both wheels at the sum of their targets; a push while Idle starts
/// a new chain from where the wheels are. Within a segment each wheel's progress fraction is
/// compared: if the right wheel is behind the target ratio (progress_right / span_right below
/// progress_left / span_left) the right duty goes up and the left down by
/// ratio_gain * error_counts, above it the opposite, at it both run at the ramped base duty.
class MotionExecutor {
 public:
  /// Segment queue capacity.
  static constexpr uint8_t kCapacity = 4;

  explicit MotionExecutor(const ExecutorConfig& cfg);

  /// Drops all segments and stops; wheel positions restart at 0.
  void clear();
  /// Appends a segment (|left|, |right| <= 262143 counts; larger is Status::Invalid).
  /// Returns Status::Full when kCapacity segments are queued.
  Status push(const WheelTarget& t);
  /// Appends every segment of @p plan; Status::Full (nothing appended) if they do not all fit.
  Status push_plan(const SegmentPlan& plan);
  /// Leaves the Stalled state and continues the current segment.
  void resume();

  /// One control tick: @p delta are the wheel counts since the previous tick (EncoderTracker::
  /// update), @p now_ms the tick time (for stall detection). Returns the duties to apply;
  /// {0, 0} when idle or stalled.
  MotorCommand step(const WheelCounts& delta, uint32_t now_ms);

  MotionState state() const { return state_; }
  /// Segments not yet finished (including the running one).
  uint8_t pending() const { return count_; }

 private:
  void start_segment();
  ExecutorConfig cfg_;
  WheelTarget queue_[kCapacity];
  uint8_t head_;
  uint8_t count_;
  MotionState state_;
  bool segment_started_;
  int32_t pos_left_, pos_right_;      // cumulative wheel counts since clear()
  int32_t goal_left_, goal_right_;    // cumulative goal of the running segment
  int32_t start_left_, start_right_;  // wheel positions when the running segment started
  uint32_t last_motion_ms_;           // time of the last count change (stall detection)
  bool timing_;                       // last_motion_ms_ is valid
};

}  // namespace hm
