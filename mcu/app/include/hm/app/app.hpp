/// @file
/// The HandyMap firmware app: everything between the HAL and the bridge. It speaks the wire
/// protocol (Hello on boot, Telemetry, SonarScan, GridStrip / GridDelta, StatusLog, Ack, Pong),
/// obeys Goal / Waypoints / Velocity / Mode / PoseCorrection / StripAck / StripRestore /
/// MapSnapshotRequest / Ping / HelloRequest, maps with the HIMM window, steers with behaviours
/// arbitrated by priority (VFH when it finds a direction), corrects the pose on tape landmarks,
/// and stops the motors when the link goes silent.
///
/// Use (AVR main and host_sim runner alike):
///   hal::board_init();                       // host: SimBoard::instance().reset() instead
///   app::app_init(hal::time_us(), boot);     // once; sends Hello, enables the watchdog
///   for (;;) app::app_step(hal::time_us());  // as often as possible (>= every 1 ms for sonar
///   timing)
/// app_set_landmarks() may be called any time after app_init() (e.g. by the runner from the world).
/// All I/O goes through the HAL; time comes in as an argument (only the tick-duration
/// measurement at the end of app_step reads hal::time_us()).
#pragma once
#include <stdint.h>

#include "hm/core/arbiter.hpp"
#include "hm/core/behaviour.hpp"
#include "hm/core/landmark.hpp"
#include "hm/core/status.hpp"

namespace hm {
namespace app {

/// What the board knows about the last reset (AVR: MCUSR bits and the .noinit assert id).
struct BootInfo {
  uint8_t reset_cause_flags;  ///< proto::ResetCauseBit set
  uint16_t last_assert_id;    ///< HM_ASSERT id that caused the reset, 0 = none
};

/// Counters and state the app exposes for tests, the simulator and StatusLog.
struct AppStatus {
  uint32_t now_ms;  ///< app clock (ms since app_init)
  int32_t x_mm;     ///< pose estimate
  int32_t y_mm;
  bam16_t heading_bam;
  DriveMode mode;          ///< mode in effect (Stop while the link is silent)
  uint8_t robot_mode;      ///< last commanded proto::RobotMode
  bool link_up;            ///< a valid frame arrived within the link timeout
  BehaviourId winner;      ///< behaviour that won the last arbitration (Count = none)
  MotorCmd motors;         ///< duties last given to hal::motor_set
  uint8_t waypoint_index;  ///< current waypoint (== waypoint_count when done)
  uint8_t waypoint_count;
  uint16_t rx_frames;         ///< valid frames handled
  uint16_t rx_rejected;       ///< garbage: rejected frames + undecodable or unexpected messages
  uint16_t tx_frames;         ///< frames written to the UART
  uint16_t tx_dropped;        ///< frames not sent because the UART tx buffer was full
  uint16_t sonar_readings;    ///< readings applied to the grid
  uint16_t sonar_rejected;    ///< readings rejected (range limits, outside window)
  uint16_t strips_sent;       ///< GridStrip frames (with retransmissions)
  uint16_t strips_dropped;    ///< strips dropped unacknowledged from a full queue
  bool strips_continued;      ///< this boot kept the last boot's unacked strips and numbering
  uint16_t scrolls_deferred;  ///< grid ticks a scroll waited for room in the strip queue
  uint16_t window_restarts;   ///< windows discarded after a re-registering pose jump
  uint16_t deltas_sent;       ///< GridDelta frames
  uint16_t landmark_fixes;    ///< accepted landmark corrections
  uint16_t landmark_rejects;  ///< crossings rejected (gate, ambiguous, along the line)
  uint16_t loop_overruns;     ///< scheduler late starts + ticks over budget
  bool vfh_valid;             ///< the last VFH evaluation produced a direction
  bam16_t vfh_heading_bam;
};

/// Resets all app state, enables the watchdog (HM_CFG_APP_WATCHDOG_MS), stops the motors and sends
/// Hello (and a Boot StatusLog) on the UART. @p now_us: hal::time_us() now.
void app_init(uint32_t now_us, const BootInfo& boot);

/// One main-loop pass at @p now_us (hal::time_us(), wrapping): drains the UART, polls the sonars,
/// runs the scheduled tasks that are due, feeds the watchdog.
void app_step(uint32_t now_us);

/// Replaces the landmark table (tape lines, see landmark.hpp) with @p count entries copied from
/// @p table. Returns Status::Full (table unchanged) when count > HM_CFG_APP_LANDMARKS.
Status app_set_landmarks(const Landmark* table, uint8_t count);

/// Current counters and state.
const AppStatus& app_status();
/// Strips waiting for their StripAck in the queue kept across resets (0 without the grid).
uint8_t app_strips_queued();
/// The HIMM window's origin (global cells of its first column and row) and size in cells into
/// the non-null pointers. Returns false (nothing written) in a build without the grid.
bool app_window(int16_t* origin_x_cells, int16_t* origin_y_cells, uint8_t* w_cells,
                uint8_t* h_cells);
/// HIMM code (0 never observed, count + 1; hm/core/himm.hpp) of global cell (x_cells, y_cells);
/// 0 outside the window or without the grid.
uint8_t app_window_code(int16_t x_cells, int16_t y_cells);

}  // namespace app
}  // namespace hm
