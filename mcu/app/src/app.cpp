// Firmware app: boot, the cooperative task table, odometry, landmarks and the control loop
// (behaviours -> arbitration -> motors). Wire protocol in app_link.cpp, mapping in app_map.cpp.
#include <string.h>

#include "app_state.hpp"
#include "hm/core/flash.hpp"
#include "hm/core/util.hpp"
#include "hm/hal/adc.hpp"
#include "hm/hal/encoder.hpp"
#include "hm/hal/motor.hpp"
#include "hm/hal/system.hpp"
#include "hm/hal/time.hpp"

namespace hm {
namespace app {
namespace {

constexpr DriveGeometry kGeometry = {HM_CFG_APP_WHEEL_DIAMETER_UM, HM_CFG_APP_WHEEL_BASE_UM,
                                     HM_CFG_APP_COUNTS_PER_MOTOR_REV, HM_CFG_APP_GEAR_NUM,
                                     HM_CFG_APP_GEAR_DEN};
constexpr OdometryParams kOdoParams = make_odometry_params(kGeometry);

#if HM_CFG_APP_LANDMARK
/// Ground sensor: white floor reads low, dark tape high (10-bit ADC), 3-sample debounce at 10 ms,
/// gate 150 mm (tape lines must be > 300 mm apart), at most 120 mm travelled on one tape. In flash
/// (read with flash_read()), like kSquareExecutor: both are only copied into their owners.
constexpr LandmarkConfig kLandmarkConfig HM_FLASH = {
    600, 450, true, 3, 150, 120, kGroundSensorFwdMm, 0};
#endif

constexpr BehaviourConfig behaviour_config() {
  BehaviourConfig c = kDefaultBehaviourConfig;
  c.wheel_base_mm = static_cast<uint16_t>(HM_CFG_APP_WHEEL_BASE_UM / 1000u);
  return c;
}

#if HM_CFG_APP_SQUARE
/// Square demo executor: wheel-count-ratio control at cruise 150, ramp down over 200 counts
/// (~28 mm), stall after 1 s without counts; other fields at their zero defaults.
constexpr ExecutorConfig square_executor() {
  ExecutorConfig c{};
  c.cruise_duty = 150;
  c.min_duty = 60;
  c.ratio_gain_q8 = 512;
  c.slow_down_counts = 200;
  c.stall_ms = 1000;
  return c;
}
constexpr ExecutorConfig kSquareExecutor HM_FLASH = square_executor();
#endif  // HM_CFG_APP_SQUARE

void feed_watchdog(void* /*ctx*/) {
  hal::watchdog_feed();
}

#if HM_CFG_APP_SQUARE
WheelTarget square_segment(uint8_t i) {
  return (i & 1u) == 0 ? straight_counts(kOdoParams, kSquareSideMm)
                       : turn_counts(kOdoParams, kBamQuarterTurn);
}

// Square demo: keeps the executor's queue topped up and returns its duties; ends in Idle.
MotorCmd square_step(uint32_t now_ms) {
  App& a = g_app;
  while (a.square_next < kSquareSegments && a.motion.pending() < MotionExecutor::kCapacity) {
    a.motion.push(square_segment(a.square_next++));
  }
  const MotorCommand c = a.motion.step(a.control_delta, now_ms);
  if (a.motion.state() == MotionState::Idle && a.square_next == kSquareSegments) {
    a.robot_mode = static_cast<uint8_t>(proto::RobotMode::Idle);
    post_event(proto::EventId::GoalReached, -1);  // -1: the square is complete
  } else if (a.motion.state() == MotionState::Stalled) {
    post_event(proto::EventId::Stall, 3);
    a.robot_mode = static_cast<uint8_t>(proto::RobotMode::Idle);
  }
  return MotorCmd{c.left_duty, c.right_duty};
}
#endif  // HM_CFG_APP_SQUARE

// ---- tasks -----------------------------------------------------------------------------------

// Encoders -> odometry; ground sensor -> landmark correction.
void task_sense(void* /*ctx*/, uint32_t now_ms) {
  App& a = g_app;
  a.odo_ms = now_ms;
  hal::EncoderCounts raw;
  hal::encoder_read(&raw);
  const WheelCounts d = a.enc.update(raw, now_ms);
  a.odo.update(d.left, d.right);
#if HM_CFG_APP_SQUARE
  a.control_delta.left += d.left;
  a.control_delta.right += d.right;
#endif
#if HM_CFG_APP_LANDMARK
  const PoseMm p = current_pose();
  LandmarkCorrection corr;
  const LandmarkEvent ev = a.landmark.update(hal::adc_get(hal::AdcChannel::Ground), p.x_mm, p.y_mm,
                                             p.heading_bam, &corr);
  if (ev == LandmarkEvent::Corrected) {
    Pose pose = a.odo.pose();
    const int32_t delta_q8 = corr.delta_mm * 256;
    if (corr.axis == LandmarkAxis::X) {
      pose.x_mm_q8 += delta_q8;
    } else {
      pose.y_mm_q8 += delta_q8;
    }
    a.odo.set_pose(pose);
    if (a.status.landmark_fixes != 0xFFFFu) ++a.status.landmark_fixes;
  } else if (ev != LandmarkEvent::None) {
    if (a.status.landmark_rejects != 0xFFFFu) ++a.status.landmark_rejects;
  }
#endif
}

DriveMode drive_mode_of(uint8_t robot_mode) {
  switch (static_cast<proto::RobotMode>(robot_mode)) {
    case proto::RobotMode::Manual:
      return DriveMode::Manual;
    case proto::RobotMode::Explore:
      return DriveMode::Explore;
    case proto::RobotMode::Goal:
      return DriveMode::Goal;
    case proto::RobotMode::Light:
      return DriveMode::Light;
    case proto::RobotMode::Idle:
    case proto::RobotMode::Square:
    case proto::RobotMode::SelfTest:
      break;
  }
  return DriveMode::Stop;
}

// Link watchdog, command timeouts, behaviours, arbitration, motors.
void task_control(void* /*ctx*/, uint32_t now_ms) {
  App& a = g_app;
  a.status.link_up = now_ms - a.last_rx_ms <= kLinkTimeoutMs && a.status.rx_frames > 0;
  if (!a.status.link_up && a.robot_mode != static_cast<uint8_t>(proto::RobotMode::Idle)) {
    // Silent link: stop and stay stopped until the bridge commands a mode again.
    a.robot_mode = static_cast<uint8_t>(proto::RobotMode::Idle);
    a.wp_count = 0;
    a.wp_index = 0;
#if HM_CFG_APP_SELFTEST
    a.self_test.abort();
#endif
  }
  if (static_cast<int32_t>(now_ms - a.manual_until_ms) > 0) a.manual = MotorCmd{0, 0};

  for (uint8_t i = 0; i < kRangeSlots; ++i) {
    if (static_cast<uint16_t>(static_cast<uint16_t>(now_ms) - a.range_ms[i]) > kRangeMaxAgeMs) {
      a.range_mm[i] = kRangeNoEcho;
    }
  }
  const PoseMm p = current_pose();
  BehaviourInputs in;
  in.range_mm = a.range_mm;
  in.bearing_bam = kSlotBearings.bam;
  in.sonar_count = kRangeSlots;
  in.x_mm = p.x_mm;
  in.y_mm = p.y_mm;
  in.heading_bam = p.heading_bam;
  in.goal_valid = a.wp_index < a.wp_count;
  in.goal_seq = a.goal_seq;
  in.goal_x_mm = in.goal_valid ? a.waypoints[a.wp_index].x_mm : 0;
  in.goal_y_mm = in.goal_valid ? a.waypoints[a.wp_index].y_mm : 0;
  in.vfh_valid = a.status.vfh_valid;
  in.vfh_heading_bam = a.status.vfh_heading_bam;
  in.light_left_adc = hal::adc_get(hal::AdcChannel::LightLeft);
  in.light_right_adc = hal::adc_get(hal::AdcChannel::LightRight);
  in.manual = a.manual;

  const DriveMode mode = drive_mode_of(a.robot_mode);
  behaviours_step(flash_read(kAppBehaviourConfig), in, now_ms, mode, a.bst, a.arb);
  MotorCmd m = a.arb.prioritize();
#if HM_CFG_APP_SQUARE
  if (a.robot_mode == static_cast<uint8_t>(proto::RobotMode::Square)) {
    m = square_step(now_ms);
  } else if (a.final_turn) {
    const MotorCommand c = a.motion.step(a.control_delta, now_ms);
    m = MotorCmd{c.left_duty, c.right_duty};
    a.final_turn = mode == DriveMode::Goal && a.motion.state() == MotionState::Running;
  }
  a.control_delta = WheelCounts{0, 0};
#endif
#if HM_CFG_APP_SELFTEST
  const bool self_test = self_test_control(now_ms, in, &m);
#else
  const bool self_test = false;
#endif
  hal::motor_set(m.left_duty, m.right_duty);
  a.enc.set_motor_direction(m.left_duty, m.right_duty);
  a.status.motors = m;
  a.status.mode = mode;
  a.status.winner = a.arb.winner() == kNoProcess ||
                            a.robot_mode == static_cast<uint8_t>(proto::RobotMode::Square) ||
                            self_test
                        ? BehaviourId::Count
                        : static_cast<BehaviourId>(a.arb.winner());

  if (in.goal_valid && a.bst.goal_reached && a.bst.goal_seq == a.goal_seq) {
    post_event(proto::EventId::GoalReached, a.wp_index);
    ++a.wp_index;
    a.goal_seq = static_cast<uint8_t>(a.goal_seq + 1u);
#if HM_CFG_APP_SQUARE
    if (a.wp_index == a.wp_count && a.goal_has_heading) {
      // Last point reached: turn in place to the requested heading (closed loop on the wheels).
      a.goal_has_heading = false;
      a.motion.clear();
      a.motion.push(turn_counts(kOdoParams, bam_diff(a.goal_heading_bam, p.heading_bam)));
      a.final_turn = true;
    }
#endif
  }
}

void task_grid(void* /*ctx*/, uint32_t /*now_ms*/) {
  map_follow_and_vfh();
}

void task_map_tx(void* /*ctx*/, uint32_t /*now_ms*/) {
  map_tx();
}

void task_telemetry(void* /*ctx*/, uint32_t now_ms) {
  App& a = g_app;
  send_telemetry();
  (void)now_ms;
  a.history[a.history_next] = PoseSnap{a.odo_ms, a.odo.pose(), true};
  a.history_next = static_cast<uint8_t>((a.history_next + 1u) % kPoseHistory);
}

void task_status(void* /*ctx*/, uint32_t /*now_ms*/) {
  send_status_log(static_cast<uint16_t>(proto::EventId::Periodic), 0);
  g_app.worst_tick_us = 0;
}

static_assert(kMotorTauMs <= EncoderTracker::kMaxMotorTauMs,
              "HM_CFG_MOTOR_TAU_MS: the encoder's lag model takes at most 255 ms");

void reset_state(uint32_t now_us, const BootInfo& boot) {
  App& a = g_app;
  a.last_us = now_us;
  a.now_ms = 0;
  a.odo_ms = 0;
  a.us_acc = 0;
  a.worst_tick_us = 0;
  a.overrun_event_ms = static_cast<uint32_t>(0) - kStatusMs;
  a.rx.reset();
  a.rx.clear_counters();
  a.tx_seq = 0;
  a.last_rx_ms = 0;
  a.boot = boot;
  a.mounts_due = false;
  a.robot_mode = static_cast<uint8_t>(proto::RobotMode::Idle);
  a.manual = MotorCmd{0, 0};
  a.manual_until_ms = 0;
  a.wp_count = 0;
  a.wp_index = 0;
  a.goal_seq = 0;
#if HM_CFG_APP_SQUARE
  a.motion = MotionExecutor(flash_read(kSquareExecutor));
  a.square_next = kSquareSegments;
  a.final_turn = false;
  a.goal_has_heading = false;
  a.goal_heading_bam = 0;
  a.control_delta = WheelCounts{0, 0};
#endif
  behaviour_state_reset(a.bst);
  a.arb.clear();
  behaviours_init(a.arb);
  for (uint8_t i = 0; i < kRangeSlots; ++i) {
    a.range_mm[i] = kRangeNoEcho;
    a.range_ms[i] = 0;
  }
  a.enc = EncoderTracker(kEncoderQuadrature, kMotorTauMs);
  hal::EncoderCounts raw;
  hal::encoder_read(&raw);
  a.enc.reset(raw, a.now_ms);
  a.odo = Odometry(kOdoParams);
  memset(a.history, 0, sizeof(a.history));
  a.history_next = 0;
  a.telemetry_pose = a.odo.pose();
  a.telemetry_ms = 0;
#if HM_CFG_APP_LANDMARK
  a.landmark = LandmarkDetector(flash_read(kLandmarkConfig), a.landmarks, 0);
#endif
  a.event_count = 0;
  a.sched.reset(kTickBudgetMs, feed_watchdog, nullptr);
  memset(&a.status, 0, sizeof(a.status));
  a.status.mode = DriveMode::Stop;
  a.status.winner = BehaviourId::Count;
#if HM_CFG_APP_SELFTEST
  a.self_test.abort();
  a.self_test_report_due = false;
#endif
}

}  // namespace

const BehaviourConfig kAppBehaviourConfig HM_FLASH = behaviour_config();
const SlotBearings kSlotBearings HM_FLASH = make_slot_bearings();
App g_app;

#if HM_CFG_APP_SQUARE
#define HM_APP_MOTION_INIT motion(flash_read(kSquareExecutor)),
#else
#define HM_APP_MOTION_INIT
#endif
#if HM_CFG_APP_SELFTEST
#define HM_APP_SELFTEST_INIT , self_test(kSelfTestDefaults)
#else
#define HM_APP_SELFTEST_INIT
#endif
#if HM_CFG_APP_LANDMARK
App::App()
    : HM_APP_MOTION_INIT odo(kOdoParams),
      landmark(flash_read(kLandmarkConfig), landmarks, 0) HM_APP_SELFTEST_INIT {}
#else
App::App() : HM_APP_MOTION_INIT odo(kOdoParams) HM_APP_SELFTEST_INIT {}
#endif
#undef HM_APP_SELFTEST_INIT
#undef HM_APP_MOTION_INIT

PoseMm current_pose() {
  const Pose& p = g_app.odo.pose();
  return PoseMm{pose_x_mm(p), pose_y_mm(p), heading_bam(p)};
}

Status apply_pose_correction(const proto::PoseCorrection& c) {
  App& a = g_app;
  for (uint8_t i = 0; i < kPoseHistory; ++i) {
    const PoseSnap& s = a.history[i];
    if (!s.used || s.time_ms != c.time_ms) continue;
    // Shift the current pose by the correction of the pose at c.time_ms (the motion since then
    // is kept; its rotation by the heading change is neglected: corrections are small). The
    // shift is taken from the pose as the Telemetry reported it (whole mm and bam16), so that
    // the bridge, which only knows that pose, knows the shift exactly; the sub-mm remainder of
    // the pose is kept.
    Pose now = a.odo.pose();
    now.x_mm_q8 += (c.x_mm - pose_x_mm(s.pose)) * 256;
    now.y_mm_q8 += (c.y_mm - pose_y_mm(s.pose)) * 256;
    now.heading_bam32 +=
        static_cast<uint32_t>(static_cast<uint16_t>(c.heading_bam - heading_bam(s.pose))) << 16;
    a.odo.set_pose(now);
    map_after_pose_jump();
    // Later snapshots are now inconsistent with the corrected pose.
    for (uint8_t k = 0; k < kPoseHistory; ++k) a.history[k].used = false;
    return Status::Ok;
  }
  return Status::Timeout;
}

Status set_robot_mode(uint8_t mode) {
  App& a = g_app;
  if (mode > static_cast<uint8_t>(proto::RobotMode::SelfTest)) return Status::Invalid;
#if !HM_CFG_APP_SELFTEST
  // No self-test in this image (the board's check image has it): the mode is unchanged.
  if (mode == static_cast<uint8_t>(proto::RobotMode::SelfTest)) return Status::Invalid;
#endif
#if HM_CFG_APP_SQUARE
  if (mode == static_cast<uint8_t>(proto::RobotMode::Square)) {
    // (Re)start the square from the current pose.
    a.motion.clear();
    a.square_next = 0;
  }
  a.final_turn = false;
#else
  // No motion executor in this build: the square demo does not run (the mode is unchanged).
  if (mode == static_cast<uint8_t>(proto::RobotMode::Square)) return Status::Invalid;
#endif
#if HM_CFG_APP_SELFTEST
  self_test_on_mode(mode);  // after every refusal above: a refused mode leaves a test alone
#endif
  a.robot_mode = mode;
  return Status::Ok;
}

// noinline: under link-time optimisation (the uno build) app_init() would be inlined into main()
// and its ~140 B of temporaries would stay on the stack for the whole run.
__attribute__((noinline)) void app_init(uint32_t now_us, const BootInfo& boot) {
  hal::motor_set(0, 0);
  hal::watchdog_enable(kWatchdogMs);
  reset_state(now_us, boot);
  map_init(now_us);
  App& a = g_app;
  a.sched.add(HM_FLASH_STR("sense"), task_sense, nullptr, kSenseMs, 0);
  a.sched.add(HM_FLASH_STR("control"), task_control, nullptr, kControlMs, 1);
  a.sched.add(HM_FLASH_STR("grid"), task_grid, nullptr, kGridMs, 3);
  a.sched.add(HM_FLASH_STR("map_tx"), task_map_tx, nullptr, kMapTxMs, 5);
  a.sched.add(HM_FLASH_STR("telemetry"), task_telemetry, nullptr, kTelemetryMs, 7);
  a.sched.add(HM_FLASH_STR("status"), task_status, nullptr, kStatusMs, kStatusMs);
  send_hello();
  post_event(proto::EventId::Boot, boot.reset_cause_flags);
  if (boot.last_assert_id != 0) post_event(proto::EventId::AssertFailed, boot.last_assert_id);
  flush_events();
}

void app_step(uint32_t now_us) {
  App& a = g_app;
  // App clock: whole milliseconds accumulated from microsecond steps (wrap-safe).
  const uint32_t dt_us = now_us - a.last_us;
  a.last_us = now_us;
  const uint32_t acc_us = a.us_acc + dt_us;
  a.now_ms += acc_us / 1000u;
  a.us_acc = static_cast<uint16_t>(acc_us % 1000u);
  const uint32_t now_ms = a.now_ms;

  link_poll();
  map_poll_sonar(now_us);
  a.sched.run(now_ms);
  const uint32_t took_us = hal::time_us() - now_us;
  const uint16_t tick_overruns = a.sched.tick_overruns();
  a.sched.end_tick(now_ms + took_us / 1000u);
  if (a.sched.tick_overruns() != tick_overruns && now_ms - a.overrun_event_ms >= kStatusMs) {
    // At most one LoopOverrun event per status period (the counter in StatusLog has them all).
    a.overrun_event_ms = now_ms;
    post_event(proto::EventId::LoopOverrun, static_cast<int32_t>(took_us));
  }
  const uint16_t took16 = took_us > 0xFFFFu ? 0xFFFFu : static_cast<uint16_t>(took_us);
  if (took16 > a.worst_tick_us) a.worst_tick_us = took16;

  const PoseMm p = current_pose();
  a.status.now_ms = now_ms;
  a.status.x_mm = p.x_mm;
  a.status.y_mm = p.y_mm;
  a.status.heading_bam = p.heading_bam;
  a.status.robot_mode = a.robot_mode;
  a.status.waypoint_index = a.wp_index;
  a.status.waypoint_count = a.wp_count;
  a.status.loop_overruns = a.sched.total_overruns();
}

Status app_set_landmarks(const Landmark* table, uint8_t count) {
#if HM_CFG_APP_LANDMARK
  if (count > kMaxLandmarks) return Status::Full;
  App& a = g_app;
  for (uint8_t i = 0; i < count; ++i) a.landmarks[i] = table[i];
  a.landmark = LandmarkDetector(flash_read(kLandmarkConfig), a.landmarks, count);
  return Status::Ok;
#else
  (void)table;
  return count == 0 ? Status::Ok : Status::Full;
#endif
}

const AppStatus& app_status() {
  return g_app.status;
}

}  // namespace app
}  // namespace hm
