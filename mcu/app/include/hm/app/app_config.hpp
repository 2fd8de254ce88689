/// @file
/// Configuration of the firmware app (rates, link timeouts, queue sizes, robot geometry). Every
/// value is an HM_CFG_APP_* macro that the board's hm_board_config.hpp may set; the defaults here
/// are the full (ATmega2560) configuration, and HM_CFG_APP_REDUCED 1 switches the defaults to the
/// reduced one that fits the ATmega328P's 2 KB (smaller queues and frames, slower rates).
/// Budgets that follow from the values are static_asserted at the end.
#pragma once
#include <stdint.h>

#include "hm/core/config.hpp"
#include "hm/core/grid_config.hpp"
#include "hm/proto/messages.hpp"

/// Places a variable in RAM the C runtime leaves alone at start-up, so that it survives a watchdog
/// or external reset (AVR: .noinit, garbage after power-on). Elsewhere a plain zeroed global: the
/// host simulator keeps it across its firmware resets by not touching it.
#if defined(__AVR__)
#define HM_NOINIT __attribute__((section(".noinit")))
#else
#define HM_NOINIT
#endif

/// 1: reduced defaults for 2 KB parts. Defaults to 1 on the ATmega328P (HM_CFG_MCU_ID 2) so that
/// the uno build fits without board-file changes; a board file may set it explicitly.
#ifndef HM_CFG_APP_REDUCED
#if HM_CFG_MCU_ID == 2
#define HM_CFG_APP_REDUCED 1
#else
#define HM_CFG_APP_REDUCED 0
#endif
#endif

#ifndef HM_CFG_SONAR_COUNT
#define HM_CFG_SONAR_COUNT 8
#endif
#ifndef HM_CFG_SONAR_SWEEP
#define HM_CFG_SONAR_SWEEP 0
#endif
#ifndef HM_CFG_ENCODER_QUADRATURE
#define HM_CFG_ENCODER_QUADRATURE 1
#endif
/// Motor time constant (ms) for single-channel encoders: the direction of their edges follows the
/// command through this lag (EncoderTracker). 0: the last command's sign. Unused for quadrature.
#ifndef HM_CFG_MOTOR_TAU_MS
#define HM_CFG_MOTOR_TAU_MS 0
#endif
#ifndef HM_CFG_UART_TX_BYTES
#define HM_CFG_UART_TX_BYTES 256
#endif

// ---- rates (ms) ------------------------------------------------------------------------------
/// Odometry, ground and light sensors.
#ifndef HM_CFG_APP_SENSE_MS
#define HM_CFG_APP_SENSE_MS 10
#endif
/// Behaviours + arbitration + motors.
#ifndef HM_CFG_APP_CONTROL_MS
#define HM_CFG_APP_CONTROL_MS 20
#endif
/// Grid window follow + VFH.
#ifndef HM_CFG_APP_GRID_MS
#define HM_CFG_APP_GRID_MS 50
#endif
/// Telemetry message period.
#ifndef HM_CFG_APP_TELEMETRY_MS
#define HM_CFG_APP_TELEMETRY_MS (HM_CFG_APP_REDUCED ? 200 : 100)
#endif
/// Map traffic (strips, deltas) period.
#ifndef HM_CFG_APP_MAP_TX_MS
#define HM_CFG_APP_MAP_TX_MS (HM_CFG_APP_REDUCED ? 100 : 50)
#endif
/// Periodic StatusLog period.
#ifndef HM_CFG_APP_STATUS_MS
#define HM_CFG_APP_STATUS_MS 1000
#endif
/// Link silence after which the motors stop and the mode drops to Idle.
#ifndef HM_CFG_APP_LINK_TIMEOUT_MS
#define HM_CFG_APP_LINK_TIMEOUT_MS 1000
#endif
/// Velocity command lifetime when the command's timeout_ms is 0.
#ifndef HM_CFG_APP_VELOCITY_TIMEOUT_MS
#define HM_CFG_APP_VELOCITY_TIMEOUT_MS 500
#endif
/// Unacknowledged strips are resent after this long.
#ifndef HM_CFG_APP_STRIP_RESEND_MS
#define HM_CFG_APP_STRIP_RESEND_MS 500
#endif
/// Longest acceptable app_step(), ms (longer ones count as loop overruns).
#ifndef HM_CFG_APP_TICK_BUDGET_MS
#define HM_CFG_APP_TICK_BUDGET_MS 10
#endif
/// Hardware watchdog timeout.
#ifndef HM_CFG_APP_WATCHDOG_MS
#define HM_CFG_APP_WATCHDOG_MS 250
#endif

// ---- capacities ------------------------------------------------------------------------------
/// Evicted strips kept until acknowledged (the oldest is dropped when full).
#ifndef HM_CFG_APP_STRIP_QUEUE
#define HM_CFG_APP_STRIP_QUEUE (HM_CFG_APP_REDUCED ? 2 : 6)
#endif
/// Cells per GridDelta frame (<= proto::GridDelta::kMaxCells); also the delta block size.
#ifndef HM_CFG_APP_DELTA_CELLS
#define HM_CFG_APP_DELTA_CELLS (HM_CFG_APP_REDUCED ? 16 : 36)
#endif
/// Readings per SonarScan frame (<= proto::SonarScan::kMaxReadings).
#ifndef HM_CFG_APP_SCAN_READINGS
#define HM_CFG_APP_SCAN_READINGS (HM_CFG_APP_REDUCED ? 4 : 8)
#endif
/// Waypoints held (<= proto::Waypoints::kMaxPoints).
#ifndef HM_CFG_APP_WAYPOINTS
#define HM_CFG_APP_WAYPOINTS (HM_CFG_APP_REDUCED ? 4 : 8)
#endif
/// Landmarks the app can hold (set with app_set_landmarks()).
#ifndef HM_CFG_APP_LANDMARKS
#define HM_CFG_APP_LANDMARKS 6
#endif
/// Received-frame buffer (decoded bytes). 128 takes every message; the reduced 72 takes every
/// message the reduced app handles (Waypoints with 8 points is the largest, 70 bytes).
#ifndef HM_CFG_APP_RX_FRAME_BYTES
#define HM_CFG_APP_RX_FRAME_BYTES (HM_CFG_APP_REDUCED ? 72 : 128)
#endif

/// 1: keep the HIMM grid window on board (sonar rays, strip eviction, GridStrip traffic). Every
/// board maps on board; 0 leaves mapping to the bridge's SonarScan integration (Hello reports a
/// 0 x 0 window).
#ifndef HM_CFG_APP_GRID
#define HM_CFG_APP_GRID 1
#endif
/// 1: report changed blocks of the window as GridDelta (DeltaTracker, MapSnapshotRequest).
#ifndef HM_CFG_APP_DELTAS
#define HM_CFG_APP_DELTAS HM_CFG_APP_GRID
#endif
/// Bits of the DeltaTracker's per-block checksum: 16, or 8 (half the RAM; every single-cell change
/// is still seen, but a multi-cell change restoring the old 8-bit sum, under 1% of them, is missed
/// until the block changes again or is evicted as a strip).
#ifndef HM_CFG_APP_DELTA_SUM_BITS
#define HM_CFG_APP_DELTA_SUM_BITS (HM_CFG_APP_REDUCED ? 8 : 16)
#endif
/// 1: write StripRestore cells back into the window (0: StripRestore is rejected as unexpected,
/// the window refills from new readings; ~0.6 KB flash and ~270 B of stack on that path).
#ifndef HM_CFG_APP_STRIP_RESTORE
#define HM_CFG_APP_STRIP_RESTORE (HM_CFG_APP_GRID && !HM_CFG_APP_REDUCED)
#endif
/// 1: steer with VFH on the grid window (needs HM_CFG_APP_GRID, the VFH region inside the window,
/// ~300 B RAM and ~5 KB flash).
#ifndef HM_CFG_APP_VFH
#define HM_CFG_APP_VFH (HM_CFG_APP_GRID && !HM_CFG_APP_REDUCED)
#endif
/// 1: closed-loop wheel motion (MotionExecutor): the square demo (RobotMode::Square) and the
/// final turn to a Goal's heading. 0: Mode Square is rejected (Invalid) and a Goal's heading is
/// ignored (~90 B RAM, ~3.5 KB flash).
#ifndef HM_CFG_APP_SQUARE
#define HM_CFG_APP_SQUARE (HM_CFG_APP_REDUCED ? 0 : 1)
#endif
/// 1: the board self-test (RobotMode::SelfTest, answered by SelfTestReport; ~1.7 KB flash; RAM
/// ~40 B + 6 B per sonar, and a transmit buffer for its report of 22 B + 6 B per sonar). 0: Mode
/// SelfTest is rejected (Invalid). The reduced build has no flash left for it next to the grid
/// window: its boards build a separate check image instead (handymap-fw-check,
/// mcu/app/CMakeLists.txt), which has the self-test and no grid.
#ifndef HM_CFG_APP_SELFTEST
#define HM_CFG_APP_SELFTEST (HM_CFG_APP_REDUCED ? 0 : 1)
#endif
/// 1: correct the pose on tape landmarks seen by the ground sensor.
#ifndef HM_CFG_APP_LANDMARK
#define HM_CFG_APP_LANDMARK (HM_CFG_APP_REDUCED ? 0 : 1)
#endif

// ---- robot geometry --------------------------------------------------------------------------
#ifndef HM_CFG_APP_WHEEL_DIAMETER_UM
#define HM_CFG_APP_WHEEL_DIAMETER_UM 65000UL
#endif
#ifndef HM_CFG_APP_WHEEL_BASE_UM
#define HM_CFG_APP_WHEEL_BASE_UM 200000UL
#endif
#ifndef HM_CFG_APP_COUNTS_PER_MOTOR_REV
#define HM_CFG_APP_COUNTS_PER_MOTOR_REV 48
#endif
#ifndef HM_CFG_APP_GEAR_NUM
#define HM_CFG_APP_GEAR_NUM 30
#endif
#ifndef HM_CFG_APP_GEAR_DEN
#define HM_CFG_APP_GEAR_DEN 1
#endif
/// Sonar geometry: each sonar (or servo step) looks outwards along its bearing b from the point
/// (ORIGIN_X, ORIGIN_Y) + RING * (cos b, sin b) of the robot frame (x forward, y left), mm: a ring
/// around the centre, or a servo whose axis is at ORIGIN with the transducer RING from it.
#ifndef HM_CFG_APP_SONAR_ORIGIN_X_MM
#define HM_CFG_APP_SONAR_ORIGIN_X_MM 0
#endif
#ifndef HM_CFG_APP_SONAR_ORIGIN_Y_MM
#define HM_CFG_APP_SONAR_ORIGIN_Y_MM 0
#endif
#ifndef HM_CFG_APP_SONAR_RING_MM
#define HM_CFG_APP_SONAR_RING_MM 90
#endif
/// Ground sensor position ahead of the axle centre, mm.
#ifndef HM_CFG_APP_GROUND_SENSOR_FWD_MM
#define HM_CFG_APP_GROUND_SENSOR_FWD_MM 60
#endif

namespace hm {
namespace app {

constexpr uint16_t kSenseMs = HM_CFG_APP_SENSE_MS;
constexpr uint16_t kControlMs = HM_CFG_APP_CONTROL_MS;
constexpr uint16_t kGridMs = HM_CFG_APP_GRID_MS;
constexpr uint16_t kTelemetryMs = HM_CFG_APP_TELEMETRY_MS;
constexpr uint16_t kMapTxMs = HM_CFG_APP_MAP_TX_MS;
constexpr uint16_t kStatusMs = HM_CFG_APP_STATUS_MS;
constexpr uint16_t kLinkTimeoutMs = HM_CFG_APP_LINK_TIMEOUT_MS;
constexpr uint16_t kVelocityTimeoutMs = HM_CFG_APP_VELOCITY_TIMEOUT_MS;
constexpr uint16_t kStripResendMs = HM_CFG_APP_STRIP_RESEND_MS;
constexpr uint16_t kTickBudgetMs = HM_CFG_APP_TICK_BUDGET_MS;
constexpr uint16_t kWatchdogMs = HM_CFG_APP_WATCHDOG_MS;

constexpr uint8_t kStripQueueLen = HM_CFG_APP_STRIP_QUEUE;
constexpr uint8_t kDeltaCells = HM_CFG_APP_DELTA_CELLS;
constexpr uint8_t kScanReadings = HM_CFG_APP_SCAN_READINGS;
constexpr uint8_t kMaxWaypoints = HM_CFG_APP_WAYPOINTS;
constexpr uint8_t kMaxLandmarks = HM_CFG_APP_LANDMARKS;
constexpr uint16_t kRxFrameBytes = HM_CFG_APP_RX_FRAME_BYTES;
constexpr uint8_t kSonarCount = HM_CFG_SONAR_COUNT;
constexpr bool kSonarSweep = HM_CFG_SONAR_SWEEP != 0;
constexpr bool kEncoderQuadrature = HM_CFG_ENCODER_QUADRATURE != 0;
constexpr uint16_t kMotorTauMs = HM_CFG_MOTOR_TAU_MS;
constexpr uint16_t kSonarRingMm = HM_CFG_APP_SONAR_RING_MM;
constexpr int16_t kSonarOriginXMm = HM_CFG_APP_SONAR_ORIGIN_X_MM;
constexpr int16_t kSonarOriginYMm = HM_CFG_APP_SONAR_ORIGIN_Y_MM;
constexpr int16_t kGroundSensorFwdMm = HM_CFG_APP_GROUND_SENSOR_FWD_MM;

/// Longest strip the window can evict (its larger edge) and its packed size.
constexpr uint8_t kStripMaxCells = kGridW > kGridH ? kGridW : kGridH;
constexpr uint8_t kStripPackedBytes = static_cast<uint8_t>((kStripMaxCells + 1u) / 2u);

/// Largest payload the app sends: the max over the messages at the sizes configured above.
constexpr uint16_t max_u16(uint16_t a, uint16_t b) {
  return a > b ? a : b;
}
constexpr uint16_t kMaxTxPayloadBytes =
    max_u16(max_u16(35u /*Hello*/, 33u /*Telemetry*/),
            max_u16(max_u16(26u /*StatusLog*/, 15u + 4u * kScanReadings /*SonarScan*/),
                    max_u16(max_u16(HM_CFG_APP_DELTAS ? 5u + 3u * kDeltaCells /*GridDelta*/ : 0u,
                                    HM_CFG_APP_GRID ? 8u + kStripPackedBytes /*GridStrip*/ : 0u),
                            HM_CFG_APP_SELFTEST ? 22u + 6u * kSonarCount /*SelfTestReport*/ : 0u)));
/// Transmit frame buffer: largest payload + framing overhead (2 header, 2 CRC, COBS, delimiter).
constexpr uint16_t kTxFrameBytes = kMaxTxPayloadBytes + 6u;

static_assert(kStripMaxCells <= proto::GridStrip::kMaxCells, "grid edge longer than a wire strip");
static_assert(kDeltaCells >= 4 && kDeltaCells <= proto::GridDelta::kMaxCells, "delta cells 4..38");
static_assert(kScanReadings >= 1 && kScanReadings <= proto::SonarScan::kMaxReadings,
              "scan readings");
static_assert(kMaxWaypoints >= 1 && kMaxWaypoints <= proto::Waypoints::kMaxPoints, "waypoints");
static_assert(kStripQueueLen >= 1, "strip queue needs a slot");
static_assert(kRxFrameBytes >= 2u + 66u + 2u, "rx buffer must hold a Waypoints frame");
static_assert(kTxFrameBytes <= HM_CFG_UART_TX_BYTES, "every frame must fit the UART tx buffer");
static_assert(kSonarCount >= 1 && kSonarCount <= 16, "1..16 sonars");
static_assert(HM_CFG_APP_GRID || !HM_CFG_APP_VFH, "VFH needs the grid");
static_assert(HM_CFG_APP_GRID || !HM_CFG_APP_DELTAS, "deltas need the grid");
static_assert(HM_CFG_APP_DELTA_SUM_BITS == 8 || HM_CFG_APP_DELTA_SUM_BITS == 16,
              "8 or 16 bit sums");
static_assert(HM_CFG_APP_GRID || !HM_CFG_APP_STRIP_RESTORE, "StripRestore needs the grid");

}  // namespace app
}  // namespace hm
