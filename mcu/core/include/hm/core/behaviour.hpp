/// @file
/// The robot's behaviours (the lab's processes) and the table that arbitrates them:
/// collision reaction > obstacle avoidance > goal seeking > light following > wander > manual >
/// stop.
///
/// Each behaviour is a plain function in a const table (no virtual calls): it reads the shared
/// BehaviourInputs and the time, updates its own part of BehaviourState, and says whether it wants
/// the motors and with which duty. behaviours_step() runs the table, masks it with the drive mode
/// and fills an Arbiter; the caller then calls Arbiter::prioritize().
///
/// Angles: headings and bearings are binary angles (65536 = one turn, CCW positive); a positive
/// steering turn means "turn left" (right wheel faster).
#pragma once
#include <stdint.h>

#include "hm/core/arbiter.hpp"
#include "hm/core/fixed.hpp"
#include "hm/core/flash.hpp"

namespace hm {

/// Sonar range meaning "no echo" (nothing within range); compares as far.
constexpr uint16_t kRangeNoEcho = 0xFFFF;

/// The behaviours, in table order (also their index in an Arbiter filled by behaviours_init()).
enum class BehaviourId : uint8_t { Collision = 0, Avoid, Goal, Light, Wander, Manual, Stop, Count };
constexpr uint8_t kBehaviourCount = static_cast<uint8_t>(BehaviourId::Count);

/// Drive modes commanded by the bridge; each enables a subset of the behaviours.
enum class DriveMode : uint8_t {
  Stop = 0,    ///< motors off; only Stop competes
  Manual = 1,  ///< velocity command from the bridge, collision reaction still active
  Goal = 2,    ///< drive to the current waypoint: collision, avoid, goal
  Light = 3,   ///< follow the brighter light: collision, avoid, light
  Explore =
      4,  ///< wander (cruise, along the VFH direction when there is one): collision, avoid, wander
};

/// Tuning of the behaviours. All durations in ms, distances in mm, angles as binary angles.
struct BehaviourConfig {
  uint16_t collide_mm;       ///< a front reading closer than this is a bumper hit
  uint16_t collide_arc_bam;  ///< half-width of the "bumper" sector around straight ahead
  uint16_t back_ms;          ///< collision: time spent backing off
  uint16_t turn_ms;          ///< collision: time spent turning after backing off
  int16_t back_duty;         ///< collision: duty while backing (positive number, applied backwards)
  int16_t turn_duty;         ///< duty of a turn in place (collision and goal seeking)
  uint16_t avoid_mm;        ///< a front reading closer than this (but not a hit) triggers avoidance
  uint16_t avoid_arc_bam;   ///< half-width of the avoidance sector around straight ahead
  int16_t cruise_duty;      ///< forward duty when driving freely
  int16_t steer_duty;       ///< extra duty difference per quarter turn of heading error
  uint16_t goal_reach_mm;   ///< goal seeking stops within this distance of the waypoint
  uint16_t goal_slow_mm;    ///< goal seeking slows down linearly inside this distance
  uint16_t goal_pivot_bam;  ///< heading errors larger than this are fixed by turning in place
  uint16_t light_min_adc;   ///< light following is active when the brighter side reads >= this
  int16_t light_steer_duty;  ///< duty difference when one side sees all the light
  uint16_t wheel_base_mm;    ///< distance between the wheels (manual velocity conversion)
  uint16_t full_speed_mm_s;  ///< wheel speed at full duty (manual velocity conversion)
};

/// Defaults for the lab robot (HandyBoard-sized, ~200 mm wheel base).
constexpr BehaviourConfig kDefaultBehaviourConfig = {
    /*collide_mm=*/150,
    /*collide_arc_bam=*/10923 /* 60 deg */,
    /*back_ms=*/600,
    /*turn_ms=*/500,
    /*back_duty=*/150,
    /*turn_duty=*/150,
    /*avoid_mm=*/450,
    /*avoid_arc_bam=*/12288 /* 67.5 deg */,
    /*cruise_duty=*/170,
    /*steer_duty=*/120,
    /*goal_reach_mm=*/60,
    /*goal_slow_mm=*/300,
    /*goal_pivot_bam=*/8192 /* 45 deg */,
    /*light_min_adc=*/64,
    /*light_steer_duty=*/120,
    /*wheel_base_mm=*/200,
    /*full_speed_mm_s=*/400};

/// Everything the behaviours read in one cycle. Pointers must stay valid during behaviours_step().
struct BehaviourInputs {
  const uint16_t* range_mm;  ///< latest range of each sonar; kRangeNoEcho when none
  /// Mounting angle of each sonar relative to straight ahead: an HM_FLASH table (the directions
  /// are the robot's constants; read with flash_read()).
  const int16_t* bearing_bam;
  uint8_t sonar_count;  ///< entries in range_mm / bearing_bam (0 allowed, pointers may be null)
  int32_t x_mm;         ///< pose estimate, world frame
  int32_t y_mm;
  bam16_t heading_bam;
  bool goal_valid;   ///< a waypoint is set
  uint8_t goal_seq;  ///< changes whenever a new waypoint is set (re-arms goal seeking)
  int32_t goal_x_mm;
  int32_t goal_y_mm;
  bool vfh_valid;           ///< VFH produced a steering direction this cycle
  bam16_t vfh_heading_bam;  ///< VFH's chosen direction of travel, world frame
  uint16_t light_left_adc;  ///< light sensors, larger = brighter
  uint16_t light_right_adc;
  MotorCmd manual;  ///< duty requested by the bridge's velocity command
};

/// Collision-reaction phases.
enum class CollisionPhase : uint8_t { Idle = 0, Backing, Turning };

/// State the behaviours keep between cycles. Zero-initialise (or call behaviour_state_reset()).
struct BehaviourState {
  CollisionPhase phase;     ///< collision reaction state machine
  bool turn_left;           ///< collision: direction of the turn after backing off
  uint32_t phase_start_ms;  ///< collision: time the current phase started
  uint8_t goal_seq;         ///< goal_seq of the waypoint goal_reached refers to
  bool goal_reached;        ///< the waypoint goal_seq has been reached (goal seeking idles)
};

/// One row of the behaviour table: a plain function that computes (enabled, output).
struct BehaviourDesc {
  const char* name;  ///< short name (HM_FLASH)
  uint8_t priority;  ///< larger wins
  /// Runs the behaviour; sets *enabled and, when enabled, *out.
  void (*step)(const BehaviourConfig& cfg, const BehaviourInputs& in, uint32_t now_ms,
               BehaviourState& st, bool* enabled, MotorCmd* out);
};

/// The table, indexed by BehaviourId (HM_FLASH: read it with flash_read()).
extern const BehaviourDesc kBehaviourTable[kBehaviourCount] HM_FLASH;

/// Bit mask (bit i = BehaviourId i) of the behaviours allowed in @p mode. Unknown modes allow only
/// Stop.
uint8_t behaviour_mask(DriveMode mode);

/// Resets @p st: collision Idle, no goal reached.
void behaviour_state_reset(BehaviourState& st);

/// Adds every behaviour of kBehaviourTable to an empty @p arb so that process index == BehaviourId.
template <uint8_t N>
void behaviours_init(Arbiter<N>& arb) {
  static_assert(N >= kBehaviourCount, "arbiter too small for the behaviour table");
  for (uint8_t i = 0; i < kBehaviourCount; ++i) {
    const BehaviourDesc d = flash_read(kBehaviourTable[i]);
    const uint8_t id = arb.add(d.name, d.priority);
    HM_ASSERT(0x0A10, id == i);
  }
}

/// Runs every behaviour of the table at @p now_ms (ms, wrapping) and writes its enable flag (ANDed
/// with behaviour_mask(@p mode)) and output into @p arb (filled by behaviours_init()). Behaviours
/// outside the mask are still stepped with their inputs, except that a masked collision reaction
/// is reset to Idle so it does not fire stale when re-enabled.
template <uint8_t N>
void behaviours_step(const BehaviourConfig& cfg, const BehaviourInputs& in, uint32_t now_ms,
                     DriveMode mode, BehaviourState& st, Arbiter<N>& arb) {
  const uint8_t mask = behaviour_mask(mode);
  if ((mask & 1u) == 0) st.phase = CollisionPhase::Idle;
  for (uint8_t i = 0; i < kBehaviourCount; ++i) {
    bool enabled = false;
    MotorCmd out = {0, 0};
    if ((static_cast<unsigned>(mask) >> i) & 1u)
      flash_read(kBehaviourTable[i].step)(cfg, in, now_ms, st, &enabled, &out);
    arb.set(i, enabled, out);
  }
}

/// Duty command for a body velocity: @p v_mm_s forward speed, @p w_mrad_s turn rate (CCW
/// positive), using cfg.wheel_base_mm and cfg.full_speed_mm_s. Wheel speeds beyond full speed are
/// clamped to +-kMotorDutyMax (each wheel on its own). full_speed_mm_s == 0 gives {0, 0}.
MotorCmd velocity_to_duty(int16_t v_mm_s, int16_t w_mrad_s, const BehaviourConfig& cfg);

/// Differential steering: base duty @p base_duty plus a turn of @p error_bam heading error
/// (positive = target to the left) scaled by @p steer_duty_per_quarter per quarter turn
/// (16384 bam); each wheel clamped to +-kMotorDutyMax.
MotorCmd steer_duty(int16_t base_duty, int16_t error_bam, int16_t steer_duty_per_quarter);

}  // namespace hm
