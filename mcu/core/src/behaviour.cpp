// Behaviours and their table (see behaviour.hpp).
// HM_ASSERT ids of this module: 0x0A10 arbiter index differs from the behaviour id.
#include "hm/core/behaviour.hpp"

#include "hm/core/util.hpp"

namespace hm {
namespace {

int16_t clamp_duty(int32_t d) {
  return static_cast<int16_t>(clamp<int32_t>(d, -kMotorDutyMax, kMotorDutyMax));
}

bool in_arc(int16_t bearing_bam, uint16_t half_arc_bam) {
  return abs32(bearing_bam) <= static_cast<int32_t>(half_arc_bam);
}

// Bearing of range slot @p i (the table is in flash: BehaviourInputs::bearing_bam).
int16_t bearing_of(const BehaviourInputs& in, uint8_t i) {
  return flash_read(in.bearing_bam[i]);
}

// True when a sonar in the rear sector (the bumper sector turned round) reads closer than
// collide_mm: backing off would run into it.
bool rear_blocked(const BehaviourConfig& cfg, const BehaviourInputs& in) {
  const int32_t rear_from_bam = 32768 - static_cast<int32_t>(cfg.collide_arc_bam);
  for (uint8_t i = 0; i < in.sonar_count; ++i) {
    if (abs32(bearing_of(in, i)) >= rear_from_bam && in.range_mm[i] < cfg.collide_mm) return true;
  }
  return false;
}

// Collision reaction: a front reading closer than collide_mm starts back-off, then a turn in
// place away from the side of the closest hit. Hits during the manoeuvre are ignored. The back-off
// is skipped or cut short when something is as close behind (the robot is round: the turn in
// place touches nothing the back-off would not).
void collision_step(const BehaviourConfig& cfg, const BehaviourInputs& in, uint32_t now_ms,
                    BehaviourState& st, bool* enabled, MotorCmd* out) {
  if (st.phase == CollisionPhase::Idle) {
    uint16_t closest_mm = cfg.collide_mm;
    bool hit = false;
    for (uint8_t i = 0; i < in.sonar_count; ++i) {
      if (in_arc(bearing_of(in, i), cfg.collide_arc_bam) && in.range_mm[i] < closest_mm) {
        closest_mm = in.range_mm[i];
        hit = true;
        // Obstacle on the left (bearing > 0) -> turn right; straight ahead -> turn left.
        st.turn_left = bearing_of(in, i) <= 0;
      }
    }
    if (!hit) {
      *enabled = false;
      return;
    }
    st.phase = CollisionPhase::Backing;
    st.phase_start_ms = now_ms;
  }
  if (st.phase == CollisionPhase::Backing &&
      (now_ms - st.phase_start_ms >= cfg.back_ms || rear_blocked(cfg, in))) {
    st.phase = CollisionPhase::Turning;
    st.phase_start_ms = now_ms;
  }
  if (st.phase == CollisionPhase::Turning && now_ms - st.phase_start_ms >= cfg.turn_ms) {
    st.phase = CollisionPhase::Idle;
    *enabled = false;
    return;
  }
  *enabled = true;
  if (st.phase == CollisionPhase::Backing) {
    const int16_t d = clamp_duty(-static_cast<int32_t>(cfg.back_duty));
    *out = MotorCmd{d, d};
  } else {
    const int16_t t = clamp_duty(cfg.turn_duty);
    *out = st.turn_left ? MotorCmd{static_cast<int16_t>(-t), t}
                        : MotorCmd{t, static_cast<int16_t>(-t)};
  }
}

// Obstacle avoidance: readings in the avoidance sector closer than avoid_mm push the robot away,
// weighted by how deep they reach into the band; with a VFH direction it steers along that instead.
void avoid_step(const BehaviourConfig& cfg, const BehaviourInputs& in, uint32_t /*now_ms*/,
                BehaviourState& /*st*/, bool* enabled, MotorCmd* out) {
  int32_t left_push = 0;   // obstacles on the left (bearing >= 0), in mm of penetration
  int32_t right_push = 0;  // obstacles on the right (bearing < 0)
  for (uint8_t i = 0; i < in.sonar_count; ++i) {
    if (!in_arc(bearing_of(in, i), cfg.avoid_arc_bam) || in.range_mm[i] >= cfg.avoid_mm) continue;
    const int32_t depth_mm = static_cast<int32_t>(cfg.avoid_mm) - in.range_mm[i];
    if (bearing_of(in, i) >= 0) {
      left_push = max_of(left_push, depth_mm);
    } else {
      right_push = max_of(right_push, depth_mm);
    }
  }
  if (left_push == 0 && right_push == 0) {
    *enabled = false;
    return;
  }
  *enabled = true;
  const int32_t depth_mm = max_of(left_push, right_push);
  // Slow down the deeper the obstacle reaches: full cruise at the band's edge, half at contact.
  const int16_t base =
      clamp_duty(cfg.cruise_duty - static_cast<int32_t>(cfg.cruise_duty) * depth_mm /
                                       (2 * static_cast<int32_t>(cfg.avoid_mm)));
  if (in.vfh_valid) {
    *out = steer_duty(base, bam_diff(in.vfh_heading_bam, in.heading_bam), cfg.steer_duty);
    return;
  }
  // Veer away from the side that is pushed harder, by up to a quarter turn's worth of steering.
  const int32_t veer_bam = (right_push - left_push) * kBamQuarterTurn / cfg.avoid_mm;
  *out = steer_duty(
      base, static_cast<int16_t>(clamp<int32_t>(veer_bam, -kBamQuarterTurn, kBamQuarterTurn)),
      cfg.steer_duty);
}

// Goal seeking: turn toward the waypoint (or the VFH direction) and drive, slowing near it.
void goal_step(const BehaviourConfig& cfg, const BehaviourInputs& in, uint32_t /*now_ms*/,
               BehaviourState& st, bool* enabled, MotorCmd* out) {
  if (st.goal_seq != in.goal_seq) {
    st.goal_seq = in.goal_seq;
    st.goal_reached = false;
  }
  if (!in.goal_valid || st.goal_reached) {
    *enabled = false;
    return;
  }
  const int32_t dx_mm = clamp<int32_t>(in.goal_x_mm - in.x_mm, -30000, 30000);
  const int32_t dy_mm = clamp<int32_t>(in.goal_y_mm - in.y_mm, -30000, 30000);
  const uint32_t dist_mm =
      isqrt_u32(static_cast<uint32_t>(dx_mm * dx_mm) + static_cast<uint32_t>(dy_mm * dy_mm));
  if (dist_mm <= cfg.goal_reach_mm) {
    st.goal_reached = true;
    *enabled = false;
    return;
  }
  *enabled = true;
  const bam16_t want_bam = in.vfh_valid ? in.vfh_heading_bam : atan2_bam(dy_mm, dx_mm);
  const int16_t err_bam = bam_diff(want_bam, in.heading_bam);
  if (abs32(err_bam) > static_cast<int32_t>(cfg.goal_pivot_bam)) {
    const int16_t t = clamp_duty(cfg.turn_duty);
    *out =
        err_bam > 0 ? MotorCmd{static_cast<int16_t>(-t), t} : MotorCmd{t, static_cast<int16_t>(-t)};
    return;
  }
  int32_t base = cfg.cruise_duty;
  if (dist_mm < cfg.goal_slow_mm) base = base * static_cast<int32_t>(dist_mm) / cfg.goal_slow_mm;
  *out = steer_duty(clamp_duty(base), err_bam, cfg.steer_duty);
}

// Light following: steer toward the brighter of two sensors, by the normalised difference.
void light_step(const BehaviourConfig& cfg, const BehaviourInputs& in, uint32_t /*now_ms*/,
                BehaviourState& /*st*/, bool* enabled, MotorCmd* out) {
  const int32_t l = in.light_left_adc;
  const int32_t r = in.light_right_adc;
  if (max_of(l, r) < static_cast<int32_t>(cfg.light_min_adc) || l + r == 0) {
    *enabled = false;
    return;
  }
  *enabled = true;
  const int32_t turn = static_cast<int32_t>(cfg.light_steer_duty) * (l - r) / (l + r);
  *out = MotorCmd{clamp_duty(cfg.cruise_duty - turn), clamp_duty(cfg.cruise_duty + turn)};
}

// Wander: cruise straight ahead, or along the VFH direction when there is one.
void wander_step(const BehaviourConfig& cfg, const BehaviourInputs& in, uint32_t /*now_ms*/,
                 BehaviourState& /*st*/, bool* enabled, MotorCmd* out) {
  *enabled = true;
  const int16_t err_bam = in.vfh_valid ? bam_diff(in.vfh_heading_bam, in.heading_bam) : 0;
  *out = steer_duty(clamp_duty(cfg.cruise_duty), err_bam, cfg.steer_duty);
}

// Manual: the bridge's velocity command, already converted to duty.
void manual_step(const BehaviourConfig& /*cfg*/, const BehaviourInputs& in, uint32_t /*now_ms*/,
                 BehaviourState& /*st*/, bool* enabled, MotorCmd* out) {
  *enabled = true;
  *out = MotorCmd{clamp_duty(in.manual.left_duty), clamp_duty(in.manual.right_duty)};
}

// Stop: always wants the motors off; the fallback when nothing else is enabled.
void stop_step(const BehaviourConfig& /*cfg*/, const BehaviourInputs& /*in*/, uint32_t /*now_ms*/,
               BehaviourState& /*st*/, bool* enabled, MotorCmd* out) {
  *enabled = true;
  *out = MotorCmd{0, 0};
}

const char kNameCollide[] HM_FLASH = "collide";
const char kNameAvoid[] HM_FLASH = "avoid";
const char kNameGoal[] HM_FLASH = "goal";
const char kNameLight[] HM_FLASH = "light";
const char kNameWander[] HM_FLASH = "wander";
const char kNameManual[] HM_FLASH = "manual";
const char kNameStop[] HM_FLASH = "stop";

}  // namespace

const BehaviourDesc kBehaviourTable[kBehaviourCount] HM_FLASH = {
    {kNameCollide, 50, collision_step}, {kNameAvoid, 40, avoid_step},
    {kNameGoal, 30, goal_step},         {kNameLight, 20, light_step},
    {kNameWander, 15, wander_step},     {kNameManual, 10, manual_step},
    {kNameStop, 0, stop_step},
};

uint8_t behaviour_mask(DriveMode mode) {
  constexpr uint8_t kStop = 1u << static_cast<uint8_t>(BehaviourId::Stop);
  constexpr uint8_t kCollide = 1u << static_cast<uint8_t>(BehaviourId::Collision);
  constexpr uint8_t kAvoid = 1u << static_cast<uint8_t>(BehaviourId::Avoid);
  switch (mode) {
    case DriveMode::Manual:
      return kStop | kCollide | (1u << static_cast<uint8_t>(BehaviourId::Manual));
    case DriveMode::Goal:
      return kStop | kCollide | kAvoid | (1u << static_cast<uint8_t>(BehaviourId::Goal));
    case DriveMode::Light:
      return kStop | kCollide | kAvoid | (1u << static_cast<uint8_t>(BehaviourId::Light));
    case DriveMode::Explore:
      return kStop | kCollide | kAvoid | (1u << static_cast<uint8_t>(BehaviourId::Wander));
    case DriveMode::Stop:
      break;
  }
  return kStop;
}

void behaviour_state_reset(BehaviourState& st) {
  st = BehaviourState{CollisionPhase::Idle, false, 0, 0, false};
}

MotorCmd velocity_to_duty(int16_t v_mm_s, int16_t w_mrad_s, const BehaviourConfig& cfg) {
  if (cfg.full_speed_mm_s == 0) return MotorCmd{0, 0};
  // Wheel speed = v -+ w * base / 2; w in mrad/s, so divide by 2000.
  const int32_t diff_mm_s = div_round_i32(static_cast<int32_t>(w_mrad_s) * cfg.wheel_base_mm, 2000);
  const int32_t left_mm_s = v_mm_s - diff_mm_s;
  const int32_t right_mm_s = v_mm_s + diff_mm_s;
  return MotorCmd{clamp_duty(div_round_i32(left_mm_s * kMotorDutyMax, cfg.full_speed_mm_s)),
                  clamp_duty(div_round_i32(right_mm_s * kMotorDutyMax, cfg.full_speed_mm_s))};
}

MotorCmd steer_duty(int16_t base_duty, int16_t error_bam, int16_t steer_duty_per_quarter) {
  const int32_t turn = static_cast<int32_t>(error_bam) * steer_duty_per_quarter / kBamQuarterTurn;
  return MotorCmd{clamp_duty(base_duty - turn), clamp_duty(base_duty + turn)};
}

}  // namespace hm

// Rationale
// - Priorities are spaced by 10 so that a behaviour can be slotted in between without renumbering.
// - Collision reaction is time-driven (now_ms is an argument), so it is a pure function of the
//   inputs and reproduces bit for bit in host_sim. Time differences use unsigned wrap-around
//   (now_ms - start_ms), valid across the 49-day wrap of a 32-bit millisecond counter.
// - Obstacle avoidance uses the deepest penetration on each side rather than a sum, so that the
//   number of sonars in the sector does not change the gain.
// - Goal distances are clamped to +-30 m per axis so dx^2 + dy^2 fits in uint32_t (1.8e9 < 2^32).
