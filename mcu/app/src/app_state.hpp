// Internal state of the firmware app, shared by its translation units (app.cpp: tasks and
// control; app_link.cpp: the wire protocol; app_map.cpp: sonar, grid, VFH and map traffic).
// Not a public header: the app's API is hm/app/app.hpp.
#pragma once
#include <stdint.h>

#include "hm/app/app.hpp"
#include "hm/app/app_config.hpp"
#include "hm/app/delta_tracker.hpp"
#include "hm/app/strip_queue.hpp"
#include "hm/core/arbiter.hpp"
#include "hm/core/behaviour.hpp"
#include "hm/core/encoder.hpp"
#include "hm/core/grid.hpp"
#include "hm/core/kinematics.hpp"
#include "hm/core/landmark.hpp"
#include "hm/core/scheduler.hpp"
#include "hm/core/self_test.hpp"
#include "hm/core/sonar_ray.hpp"
#include "hm/core/sonar_schedule.hpp"
#include "hm/core/vfh.hpp"
#include "hm/hal/uart.hpp"
#include "hm/proto/frame.hpp"
#include "hm/proto/messages.hpp"

namespace hm {
namespace app {

/// Latest-range slots the behaviours see: one per ring sensor, or one per sweep step.
constexpr uint8_t kSweepSlots =
    static_cast<uint8_t>((static_cast<int32_t>(kSweepScheduleDefaults.sweep_max_bam) -
                          kSweepScheduleDefaults.sweep_min_bam) /
                             kSweepScheduleDefaults.sweep_step_bam +
                         1);
constexpr uint8_t kRangeSlots = kSonarSweep ? kSweepSlots : kSonarCount;
/// Direction of each range slot relative to straight ahead (signed bam): sweep step i, or ring
/// sensor i, exactly the bearing the SonarScheduler reports for its readings.
struct SlotBearings {
  int16_t bam[kRangeSlots];
};
constexpr SlotBearings make_slot_bearings() {
  SlotBearings t{};
  for (uint8_t i = 0; i < kRangeSlots; ++i) {
    t.bam[i] =
        kSonarSweep
            ? static_cast<int16_t>(static_cast<int32_t>(kSweepScheduleDefaults.sweep_min_bam) +
                                   static_cast<int32_t>(i) * kSweepScheduleDefaults.sweep_step_bam)
            : static_cast<int16_t>(
                  static_cast<uint16_t>(static_cast<uint32_t>(i) * 65536u / kSonarCount));
  }
  return t;
}
/// The slots' bearings (HM_FLASH: BehaviourInputs::bearing_bam; read with flash_read()).
extern const SlotBearings kSlotBearings HM_FLASH;
/// A range slot older than this reads as "no echo" (a dead sonar must not keep a stale obstacle).
constexpr uint16_t kRangeMaxAgeMs = 500;
/// Pose snapshots kept for PoseCorrection (taken with each Telemetry).
constexpr uint8_t kPoseHistory = HM_CFG_APP_REDUCED ? 2 : 4;
/// The lab's square demo: 4 x (36 in = 914 mm straight, 90 deg turn CCW).
constexpr uint8_t kSquareSegments = 8;
constexpr int32_t kSquareSideMm = 914;
/// Scheduled tasks: sense, control, grid, map_tx, telemetry, status.
constexpr uint8_t kTaskCount = 6;
/// Behaviour tuning of this robot (default tuning with the configured wheel base). HM_FLASH: read
/// it with flash_read().
extern const BehaviourConfig kAppBehaviourConfig HM_FLASH;
/// Events waiting to go out as StatusLog.
constexpr uint8_t kEventQueue = HM_CFG_APP_REDUCED ? 2 : 4;
/// SonarScan batches are sent at most this long after their first reading.
constexpr uint16_t kScanMaxAgeMs = 60;
/// The window scrolls when the robot's cell is more than this many cells from its centre.
constexpr uint8_t kFollowSlackCells = 2;
/// A scroll the strip queue has no room for waits, until the robot is this close to the edge.
constexpr int16_t kForceScrollMarginCells = kGridW / 8 > 2 ? kGridW / 8 : 2;

struct PoseSnap {
  uint32_t time_ms;
  Pose pose;
  bool used;
};

struct PendingEvent {
  uint16_t event_id;  // proto::EventId
  int32_t value;
};

/// Readings collected for one SonarScan (pose of the first reading).
struct ScanBatch {
  uint32_t time_ms;
  PoseMm pose;
  uint8_t count;
  proto::SonarReading readings[kScanReadings];
};

/// The whole app; one static instance (g_app). Constructed once at startup; app_init() resets
/// every member in place (no App-sized temporary: it would not fit the AVR stack).
struct App {
  App();

  // --- time
  uint32_t last_us;
  uint32_t now_ms;
  uint32_t odo_ms;  // now_ms of the last odometry update: the time telemetry poses are valid at
  uint16_t us_acc;
  uint16_t worst_tick_us;
  uint32_t overrun_event_ms;  // time of the last LoopOverrun event

  // --- link
  proto::FrameDecoder<kRxFrameBytes> rx;
  uint8_t tx_seq;
  uint32_t last_rx_ms;
  BootInfo boot;
  bool mounts_due;  // the SonarMounts after the last Hello are still to be sent

  // --- commands
  uint8_t robot_mode;  // proto::RobotMode as commanded
  MotorCmd manual;     // from Velocity
  uint32_t manual_until_ms;
  proto::Waypoint waypoints[kMaxWaypoints];
  uint8_t wp_count;
  uint8_t wp_index;
  uint8_t goal_seq;

#if HM_CFG_APP_SQUARE
  // --- closed-loop wheel motion: the square demo (RobotMode::Square) and a goal's final turn
  MotionExecutor motion;
  uint8_t square_next;        // next segment of the square to queue (kSquareSegments = done)
  bool final_turn;            // turning in place to the goal's heading
  bool goal_has_heading;      // the current Goal asks for a final heading ...
  bam16_t goal_heading_bam;   // ... this one
  WheelCounts control_delta;  // wheel counts since the last control tick
#endif

  // --- control
  BehaviourState bst;
  Arbiter<kBehaviourCount> arb;
  uint16_t range_mm[kRangeSlots];  // directions: kSlotBearings (constants, in flash)
  uint16_t range_ms[kRangeSlots];  // low 16 bits of now_ms at the reading (ages < 65 s)

  // --- odometry and landmarks
  EncoderTracker enc;
  Odometry odo;
  PoseSnap history[kPoseHistory];
  uint8_t history_next;
  Pose telemetry_pose;  // pose and time of the previous Telemetry (speed estimate)
  uint32_t telemetry_ms;
#if HM_CFG_APP_LANDMARK
  Landmark landmarks[kMaxLandmarks];
  LandmarkDetector landmark;
#endif

  // --- sonar and map
  SonarScheduler sonar;
  SonarStats sonar_stats;
  ScanBatch scan;  // readings waiting for the next SonarScan
#if HM_CFG_APP_VFH
  Vfh vfh;
#endif
#if HM_CFG_APP_DELTAS
  DeltaTracker deltas;
#endif

  // --- status
  PendingEvent events[kEventQueue];
  uint8_t event_count;
  Scheduler<kTaskCount> sched;
  AppStatus status;

#if HM_CFG_APP_SELFTEST
  // --- board self-test (RobotMode::SelfTest)
  SelfTestWith<kSonarCount> self_test;
  bool self_test_report_due;  // the test ended; its SelfTestReport is still to be sent
#endif
};

extern App g_app;

#if HM_CFG_APP_GRID
/// The grid window (owned by app_map.cpp).
GridView& grid();
/// The evicted strips not yet acked (app_map.cpp; kept across resets, see strip_queue.hpp).
StripQueue& strips();
#endif

// app_link.cpp
/// Drains the UART into the frame decoder and handles every complete frame.
void link_poll();
/// Encodes the message at @p msg of @p type (payload written by @p write) as the next frame
/// straight into the UART's tx buffer (hal::uart_tx_window(): no frame buffer of the app's own)
/// and sends it if the whole frame fits: advances the sequence number and counts tx_frames.
/// Returns false (and counts tx_dropped) when it does not fit.
bool link_send_payload(proto::MsgType type, proto::PayloadWriter write, const void* msg);
/// link_send_payload() of message @p m.
template <typename M>
bool link_send(const M& m) {
  return link_send_payload(
      M::kType,
      [](proto::Writer& w, const void* msg) { write_payload(w, *static_cast<const M*>(msg)); }, &m);
}
/// True when the UART tx buffer can take a frame of the largest size the app sends.
inline bool link_has_room() {
  return hal::uart_tx_free() >= kTxFrameBytes;
}
/// Sends Hello and marks the SonarMounts that go with it due (sent at once when the UART has room).
void send_hello();
/// Sends the SonarMounts when due and the UART has room for a largest frame. Returns false while
/// they are still due (a SonarScan must not go before them: the bridge cannot map it).
bool send_mounts_if_due();
void send_telemetry();
void send_status_log(uint16_t event_id, int32_t value);
#if HM_CFG_APP_SELFTEST
// app_self_test.cpp
/// A Mode was accepted: SelfTest (re)starts the test unless it runs, any other mode ends it.
void self_test_on_mode(uint8_t mode);
/// The control tick's self-test step at @p now_ms (ms) with the behaviours' inputs @p in: while
/// the robot is in SelfTest, *@p m is replaced by the test's duties (Idle again when it is over,
/// the report due). Sends a due report. Returns true while the robot was in SelfTest.
bool self_test_control(uint32_t now_ms, const BehaviourInputs& in, MotorCmd* m);
/// Sends the SelfTestReport of the finished self-test when one is due and the UART has room.
void send_self_test_report_if_due();
#endif
/// Queues an event for the next StatusLog (the oldest is overwritten when full).
void post_event(proto::EventId id, int32_t value);
/// Sends queued events while the UART has room.
void flush_events();

// app_map.cpp
/// Resets the grid (centred on the pose), the sonar schedule, VFH and map traffic.
void map_init(uint32_t now_us);
/// Polls the sonars; applies finished readings to the grid and the range slots; batches scans.
void map_poll_sonar(uint32_t now_us);
/// Keeps the window around the robot and evaluates VFH (grid task).
void map_follow_and_vfh();
/// After a pose correction: restarts the window around the robot when the pose jumped more than
/// a quarter window from its centre (a re-registration); smaller jumps scroll as usual.
void map_after_pose_jump();
/// Sends due strips and changed blocks (map tx task).
void map_tx();
/// Sends the pending SonarScan batch now (when it holds readings).
void map_flush_scan();

// app.cpp
/// Current pose in whole mm / bam.
PoseMm current_pose();
/// Applies a PoseCorrection taken at @p time_ms (app clock); Status::Timeout when no snapshot
/// of that time is kept.
Status apply_pose_correction(const proto::PoseCorrection& c);
/// Sets the commanded mode; Status::Invalid for modes the firmware does not run.
Status set_robot_mode(uint8_t mode);

}  // namespace app
}  // namespace hm
