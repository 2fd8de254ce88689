/// @file
/// The HandyMap message catalogue: every payload that crosses the serial link between the firmware
/// and the bridge, as plain structs with the unit in every field name, plus the protocol version
/// and the schema hash the Hello handshake compares.
///
/// Wire encoding of each struct (explicit little-endian, field by field, in declaration order) is
/// in codec.hpp; framing (header, CRC, COBS) in frame.hpp; the full spec in shared/README.md.
///
/// CHANGING A MESSAGE: edit the struct, its codec in shared/src/codec.cpp, max_payload_bytes() in
/// codec.hpp, kSchemaText below (same order, same types), the table in shared/README.md and the
/// field check in tests/shared/codec_test.cpp; the tests fail while the codec, max_payload_bytes,
/// kSchemaText and the README disagree. kSchemaHash is computed from kSchemaText, so a
/// firmware built from another catalogue announces another hash and the bridge refuses it by
/// name. Bump kProtocolVersion when the framing or the meaning of a field changes.
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace hm {
namespace proto {

/// Version of the protocol (framing + catalogue semantics). Sent in Hello and HelloRequest.
constexpr uint16_t kProtocolVersion = 1;

/// Largest payload of any message in bytes (so a decoded frame, 2 B header + payload + 2 B CRC =
/// 124 B, fits the AVR decoder's default 128-byte buffer).
constexpr size_t kMaxPayloadBytes = 120;

/// Message type, the low 6 bits of the frame's first header byte. Bit 5 is the direction:
/// 0x01..0x1F are sent by the firmware, 0x21..0x3F by the bridge; 0 is never valid.
enum class MsgType : uint8_t {
  // firmware -> bridge
  Hello = 0x01,
  Telemetry = 0x02,
  SonarScan = 0x03,
  GridDelta = 0x04,
  GridStrip = 0x05,
  StatusLog = 0x06,
  Ack = 0x07,
  Pong = 0x08,
  SonarMounts = 0x09,
  SelfTestReport = 0x0A,
  // bridge -> firmware
  HelloRequest = 0x21,
  Goal = 0x22,
  Waypoints = 0x23,
  Velocity = 0x24,
  Mode = 0x25,
  PoseCorrection = 0x26,
  MapSnapshotRequest = 0x27,
  StripAck = 0x28,
  StripRestore = 0x29,
  Ping = 0x2A,
};

/// Every MsgType, in catalogue order (for table-driven code and tests; on the AVR, reading it at
/// run time puts a 20-byte copy in RAM).
constexpr MsgType kAllMsgTypes[] = {
    MsgType::Hello,
    MsgType::Telemetry,
    MsgType::SonarScan,
    MsgType::GridDelta,
    MsgType::GridStrip,
    MsgType::StatusLog,
    MsgType::Ack,
    MsgType::Pong,
    MsgType::SonarMounts,
    MsgType::SelfTestReport,
    MsgType::HelloRequest,
    MsgType::Goal,
    MsgType::Waypoints,
    MsgType::Velocity,
    MsgType::Mode,
    MsgType::PoseCorrection,
    MsgType::MapSnapshotRequest,
    MsgType::StripAck,
    MsgType::StripRestore,
    MsgType::Ping,
};
constexpr size_t kMsgTypeCount = sizeof(kAllMsgTypes) / sizeof(kAllMsgTypes[0]);

/// True when @p raw (the low 6 bits of a header byte) names a catalogue message.
constexpr bool is_known_msg_type(uint8_t raw) {
  return (raw >= 0x01 && raw <= 0x0A) || (raw >= 0x21 && raw <= 0x2A);
}

/// True for messages the firmware sends (bit 5 clear).
constexpr bool is_from_firmware(MsgType t) {
  return (static_cast<uint8_t>(t) & 0x20u) == 0;
}

/// MCU family in Hello::mcu_id (same numbering as HM_CFG_MCU_ID in the board configs).
enum class McuId : uint8_t { Host = 0, Atmega2560 = 1, Atmega328p = 2, CortexM3 = 3 };

/// Operating mode commanded by the bridge (Mode message) and reported in Telemetry.
enum class RobotMode : uint8_t {
  Idle = 0,
  Manual = 1,
  Explore = 2,
  Goal = 3,
  Light = 4,
  Square = 5,
  SelfTest = 6,  ///< the board self-test (SelfTestReport at its end, then Idle)
};

/// The behaviour that won arbitration in the last control tick (Telemetry::behaviour_id).
enum class BehaviourId : uint8_t {
  None = 0,      ///< motors off
  Manual = 1,    ///< following a Velocity command
  Wander = 2,    ///< exploring on its own (VFH)
  GoalSeek = 3,  ///< driving to the current goal / waypoint
  Avoid = 4,     ///< obstacle avoidance overrode the others
  Light = 5,     ///< phototaxis
  Square = 6,    ///< driving the calibration square
  Escape = 7,    ///< backing out of a stall or trap
};

/// Reset cause bits (Hello::reset_cause_flags), same bit positions as the AVR MCUSR register.
enum ResetCauseBit : uint8_t {
  kResetPowerOn = 0x01,
  kResetExternal = 0x02,
  kResetBrownOut = 0x04,
  kResetWatchdog = 0x08,
  kResetJtag = 0x10,
  kResetSoftware = 0x20,  ///< watchdog reset requested by HM_ASSERT (see Hello::last_assert_id)
};

/// Event / error ids in StatusLog::event_id. Values are stable (they appear in logs and reports).
enum class EventId : uint16_t {
  None = 0,
  Boot = 1,             ///< value = reset cause flags
  Periodic = 2,         ///< regular health report, value unused
  AssertFailed = 3,     ///< value = assert id (reported after the watchdog reset)
  LoopOverrun = 4,      ///< value = tick duration in us
  RejectedReading = 5,  ///< value = (sensor index << 8) | hm::Status of the reading
  GoalReached = 6,      ///< value = waypoint index
  GoalUnreachable = 7,  ///< value = waypoint index
  Stall = 8,            ///< value = bit0 left, bit1 right motor
  TxOverflow = 9,       ///< value = bytes dropped since the last report
  RxError = 10,         ///< value = hm::Status of the rejected frame or message
  StripDropped = 11,    ///< value = strip_seq evicted before it was acknowledged
};

/// Grid strip axis (GridStrip::axis, StripRestore::axis).
enum class StripAxis : uint8_t { Row = 0, Column = 1 };  ///< Row: cells go +x; Column: cells go +y

// ------------------------------------------------------------------ firmware -> bridge

/// First message after every firmware reset and the answer to HelloRequest. Resets the bridge's
/// sequence expectation. The bridge refuses the link if protocol_version or schema_hash differ.
struct Hello {
  static constexpr MsgType kType = MsgType::Hello;
  static constexpr size_t kBoardNameBytes = 12;
  uint16_t protocol_version;         ///< kProtocolVersion of the firmware build
  uint32_t schema_hash;              ///< kSchemaHash of the firmware build
  uint8_t mcu_id;                    ///< McuId
  char board_name[kBoardNameBytes];  ///< NUL-padded, not necessarily NUL-terminated when full
  uint16_t grid_w_cells;             ///< firmware grid window width
  uint16_t grid_h_cells;             ///< firmware grid window height
  uint16_t cell_mm;                  ///< cell edge length
  uint8_t count_max;                 ///< largest HIMM count (cell codes are 0..count_max <= 15)
  uint8_t sonar_count;               ///< sonars wired (sensor indices 0..sonar_count-1)
  uint32_t build_id;                 ///< firmware build identifier (e.g. git hash prefix)
  uint8_t reset_cause_flags;         ///< ResetCauseBit set
  uint16_t last_assert_id;           ///< HM_ASSERT id that caused the last reset, 0 = none
  /// Names this boot's GridStrip numbering: the same value as the boot before when that boot's
  /// unacked strips were kept across the reset (they are sent again and the numbers go on), the
  /// next value whenever the numbering starts from 0 (a damaged queue; after a power-on the RAM's
  /// content is undefined, and reset_cause_flags says so).
  uint8_t strip_epoch;
};

/// Periodic pose and drive state (firmware's own odometry estimate).
struct Telemetry {
  static constexpr MsgType kType = MsgType::Telemetry;
  uint32_t time_ms;  ///< firmware clock
  int32_t x_mm;      ///< pose in the firmware's world frame
  int32_t y_mm;
  uint16_t heading_bam;     ///< 65536 = one turn, CCW from +x
  int32_t enc_left_counts;  ///< cumulative encoder counts, wrap modulo 2^32
  int32_t enc_right_counts;
  int16_t motor_left_permille;  ///< commanded duty, -1000..1000 (sign = direction)
  int16_t motor_right_permille;
  uint8_t behaviour_id;    ///< BehaviourId
  uint8_t mode;            ///< RobotMode
  uint8_t obstacle_flags;  ///< bit i: sonar i's last range is below the avoidance threshold
  int16_t v_mm_s;          ///< forward speed
  int16_t omega_mrad_s;    ///< yaw rate, CCW positive
};

/// One sonar reading in a SonarScan.
struct SonarReading {
  uint8_t sensor_index;  ///< 0..Hello::sonar_count-1 (or servo step for a swept sonar)
  uint16_t range_mm;     ///< measured range, meaningful when status == Ok
  uint8_t status;        ///< hm::Status of the reading (Ok, NoEcho, BelowMinRange, ...)
  uint8_t dt_ms;         ///< echo time minus SonarScan::time_ms (0..255), to interpolate the pose
};

/// A batch of sonar readings with the pose they were taken at.
struct SonarScan {
  static constexpr MsgType kType = MsgType::SonarScan;
  static constexpr size_t kMaxReadings = 16;
  uint32_t time_ms;
  int32_t x_mm;  ///< pose snapshot at time_ms
  int32_t y_mm;
  uint16_t heading_bam;
  uint8_t count;  ///< readings used, 0..kMaxReadings
  SonarReading readings[kMaxReadings];
};

/// One changed cell of the firmware's grid window.
struct CellValue {
  uint16_t cell_index;  ///< y_cells * grid_w_cells + x_cells inside the window
  uint8_t value;        ///< HIMM count 0..count_max
};

/// Cells of the firmware's window that changed since the last delta.
struct GridDelta {
  static constexpr MsgType kType = MsgType::GridDelta;
  static constexpr size_t kMaxCells = 38;
  int16_t origin_x_cells;  ///< global cell coordinates of the window's (0, 0) cell
  int16_t origin_y_cells;
  uint8_t count;  ///< cells used, 0..kMaxCells
  CellValue cells[kMaxCells];
};

/// Cells evicted from the window when it scrolled (a row or a column of it), to be acknowledged
/// with StripAck. Cell codes are 4 bits, packed two per byte, cell 0 in the low nibble.
struct GridStrip {
  static constexpr MsgType kType = MsgType::GridStrip;
  static constexpr size_t kMaxCells = 224;
  static constexpr size_t kMaxPackedBytes = kMaxCells / 2;
  uint16_t strip_seq;      ///< strip counter, +1 per strip sent (not per retransmission)
  int16_t origin_x_cells;  ///< global cell coordinates of the strip's first cell
  int16_t origin_y_cells;
  uint8_t axis;          ///< StripAxis
  uint8_t length_cells;  ///< 1..kMaxCells; (length_cells + 1) / 2 packed bytes on the wire
  uint8_t cells_packed[kMaxPackedBytes];
};

/// Health report and event log entry.
struct StatusLog {
  static constexpr MsgType kType = MsgType::StatusLog;
  uint32_t time_ms;
  uint16_t event_id;          ///< EventId
  int32_t value;              ///< event-specific, see EventId
  uint16_t free_stack_bytes;  ///< untouched bytes of the painted stack (low-water mark)
  uint16_t loop_overruns;     ///< counters below wrap modulo 65536; readers take differences
  uint16_t worst_tick_us;     ///< longest control tick since the last report
  uint16_t rejected_readings;
  uint16_t rx_crc_errors;
  uint16_t rx_seq_gaps;
  uint16_t rx_framing_errors;  ///< oversize + bad length + bad version frames
  uint16_t tx_dropped_frames;  ///< frames not sent because the UART buffer was full
};

/// Firmware acknowledgement of one bridge command.
struct Ack {
  static constexpr MsgType kType = MsgType::Ack;
  uint8_t acked_type;  ///< MsgType of the command
  uint8_t acked_seq;   ///< its frame sequence number
  uint8_t result;      ///< hm::Status: Ok, or why the command was rejected
};

/// Answer to Ping.
struct Pong {
  static constexpr MsgType kType = MsgType::Pong;
  uint32_t token;    ///< Ping::token echoed
  uint32_t time_ms;  ///< firmware clock when the Ping was handled
};

/// The sonar geometry behind SonarReading::sensor_index, sent after every Hello. Index i looks
/// along bearing b_i = first_bearing_bam + i * step_bam (mod 65536, CCW from the robot's forward
/// axis) from the point (origin_x_mm, origin_y_mm) + radius_mm * (cos b_i, sin b_i) of the robot
/// frame (x forward, y left): a ring of fixed sonars (origin 0, first 0, step 65536 / count) or
/// the servo steps of a swept sonar (origin = the servo's axis, first = the sweep's start, step =
/// its step). This is the geometry the firmware maps with.
struct SonarMounts {
  static constexpr MsgType kType = MsgType::SonarMounts;
  uint8_t count;        ///< indices 0..count-1 (sensors, or servo steps)
  int16_t origin_x_mm;  ///< centre of the ring / the servo's axis, robot frame
  int16_t origin_y_mm;
  uint16_t radius_mm;          ///< transducer distance from that centre
  uint16_t first_bearing_bam;  ///< bearing of index 0
  uint16_t step_bam;           ///< bearing step from one index to the next
};

/// One sonar's line of a SelfTestReport.
struct SelfTestSonar {
  uint8_t pings;    ///< readings taken in the test's sonar phase
  uint8_t echoes;   ///< ... of which had status Ok
  uint16_t min_mm;  ///< shortest Ok range (0 when echoes == 0)
  uint16_t max_mm;  ///< longest Ok range (0 when echoes == 0)
};

/// SelfTestReport::flags bits.
enum SelfTestFlag : uint8_t {
  kSelfTestQuadrature = 0x01,  ///< the encoders decode direction (A/B); else single channel
};

/// Result of the board self-test (RobotMode::SelfTest), sent once when the test ends (the
/// firmware is Idle again). Sonar phase first, motors off; then the left wheel alone is driven
/// forward, stopped and left to settle, then the right wheel; the Telemetry of those phases shows
/// the duties. `handymap-bridge --check` judges it.
struct SelfTestReport {
  static constexpr MsgType kType = MsgType::SelfTestReport;
  static constexpr size_t kMaxSonars = 16;
  uint8_t flags;  ///< SelfTestFlag bits
  /// Encoder counts over each wheel's run (driven forward alone, then settled):
  /// run_counts[0] = {left, right} while the left wheel ran, run_counts[1] while the right ran.
  int16_t run_counts[2][2];
  /// Light left, light right, ground: lowest and highest conversion over the test, 10-bit ADC
  /// counts (1023 = AVcc) in steps of 4.
  uint16_t adc_min_counts[3];
  uint16_t adc_max_counts[3];
  uint8_t count;  ///< sonars reported, 0..kMaxSonars (physical sensors, not servo steps)
  SelfTestSonar sonars[kMaxSonars];
};

// ------------------------------------------------------------------ bridge -> firmware

/// Asks the firmware to send Hello (e.g. after the bridge restarted); the firmware also resets its
/// receive sequence expectation and may refuse commands while versions differ.
struct HelloRequest {
  static constexpr MsgType kType = MsgType::HelloRequest;
  uint16_t protocol_version;  ///< the bridge's kProtocolVersion
  uint32_t schema_hash;       ///< the bridge's kSchemaHash
};

/// Goal::flags bits.
enum GoalFlag : uint8_t { kGoalHasHeading = 0x01 };

/// Drive to one point (replaces any waypoint list).
struct Goal {
  static constexpr MsgType kType = MsgType::Goal;
  int32_t x_mm;
  int32_t y_mm;
  uint16_t heading_bam;  ///< final heading, used when flags has kGoalHasHeading
  uint8_t flags;         ///< GoalFlag bits
};

/// One waypoint.
struct Waypoint {
  int32_t x_mm;
  int32_t y_mm;
};

/// Waypoints::flags bits.
enum WaypointsFlag : uint8_t { kWaypointsAppend = 0x01 };  ///< else replace the current list

/// A short path to follow, in order.
struct Waypoints {
  static constexpr MsgType kType = MsgType::Waypoints;
  static constexpr size_t kMaxPoints = 8;
  uint8_t flags;  ///< WaypointsFlag bits
  uint8_t count;  ///< points used, 0..kMaxPoints (0 with replace = clear the path)
  Waypoint points[kMaxPoints];
};

/// Manual drive command.
struct Velocity {
  static constexpr MsgType kType = MsgType::Velocity;
  int16_t v_mm_s;        ///< forward speed
  int16_t omega_mrad_s;  ///< yaw rate, CCW positive
  uint16_t timeout_ms;  ///< stop when no new command arrives within this time; 0 = firmware default
};

/// Operating mode change.
struct Mode {
  static constexpr MsgType kType = MsgType::Mode;
  uint8_t mode;  ///< RobotMode
};

/// Fused pose from the bridge, valid at the firmware time time_ms.
struct PoseCorrection {
  static constexpr MsgType kType = MsgType::PoseCorrection;
  uint32_t time_ms;  ///< firmware clock the pose refers to (from Telemetry/SonarScan time_ms)
  int32_t x_mm;
  int32_t y_mm;
  uint16_t heading_bam;
};

/// MapSnapshotRequest::flags bits.
enum SnapshotFlag : uint8_t { kSnapshotAsStrips = 0x01 };  ///< else as GridDelta messages

/// Asks the firmware to send its whole window.
struct MapSnapshotRequest {
  static constexpr MsgType kType = MsgType::MapSnapshotRequest;
  uint8_t flags;  ///< SnapshotFlag bits
};

/// Acknowledges one GridStrip; unacknowledged strips are resent by the firmware.
struct StripAck {
  static constexpr MsgType kType = MsgType::StripAck;
  uint16_t strip_seq;
};

/// Cells of an area the window scrolled back over, same layout as GridStrip.
struct StripRestore {
  static constexpr MsgType kType = MsgType::StripRestore;
  static constexpr size_t kMaxCells = GridStrip::kMaxCells;
  static constexpr size_t kMaxPackedBytes = GridStrip::kMaxPackedBytes;
  uint16_t strip_seq;  ///< the bridge's restore counter (the firmware Acks the frame)
  int16_t origin_x_cells;
  int16_t origin_y_cells;
  uint8_t axis;          ///< StripAxis
  uint8_t length_cells;  ///< 1..kMaxCells
  uint8_t cells_packed[kMaxPackedBytes];
};

/// Link liveness / round-trip probe.
struct Ping {
  static constexpr MsgType kType = MsgType::Ping;
  uint32_t token;
};

// ------------------------------------------------------------------ schema hash

/// Textual description of the catalogue: `Name=type{field:wiretype,...};` in wire order. Arrays
/// are `field:elem[N]`, with `count` or `length_cells` saying how many are sent. MUST be updated
/// with every message change (tests/shared/schema_test.cpp checks it names every MsgType and
/// matches each message's maximum encoded size). Firmware code must not read it at run time: on
/// the AVR it would be copied to RAM; kSchemaHash is computed from it at compile time.
constexpr char kSchemaText[] =
    "Hello=0x01{protocol_version:u16,schema_hash:u32,mcu_id:u8,board_name:u8[12],"
    "grid_w_cells:u16,grid_h_cells:u16,cell_mm:u16,count_max:u8,sonar_count:u8,build_id:u32,"
    "reset_cause_flags:u8,last_assert_id:u16,strip_epoch:u8};"
    "Telemetry=0x02{time_ms:u32,x_mm:i32,y_mm:i32,heading_bam:u16,enc_left_counts:i32,"
    "enc_right_counts:i32,motor_left_permille:i16,motor_right_permille:i16,behaviour_id:u8,"
    "mode:u8,obstacle_flags:u8,v_mm_s:i16,omega_mrad_s:i16};"
    "SonarScan=0x03{time_ms:u32,x_mm:i32,y_mm:i32,heading_bam:u16,count:u8,"
    "readings:{sensor_index:u8,range_mm:u16,status:u8,dt_ms:u8}[16]};"
    "GridDelta=0x04{origin_x_cells:i16,origin_y_cells:i16,count:u8,"
    "cells:{cell_index:u16,value:u8}[38]};"
    "GridStrip=0x05{strip_seq:u16,origin_x_cells:i16,origin_y_cells:i16,axis:u8,length_cells:u8,"
    "cells_packed:u4[224]};"
    "StatusLog=0x06{time_ms:u32,event_id:u16,value:i32,free_stack_bytes:u16,loop_overruns:u16,"
    "worst_tick_us:u16,rejected_readings:u16,rx_crc_errors:u16,rx_seq_gaps:u16,"
    "rx_framing_errors:u16,tx_dropped_frames:u16};"
    "Ack=0x07{acked_type:u8,acked_seq:u8,result:u8};"
    "Pong=0x08{token:u32,time_ms:u32};"
    "SonarMounts=0x09{count:u8,origin_x_mm:i16,origin_y_mm:i16,radius_mm:u16,first_bearing_bam:u16,"
    "step_bam:u16};"
    "SelfTestReport=0x0A{flags:u8,run_counts:i16[4],adc_min_counts:u16[3],adc_max_counts:u16[3],"
    "count:u8,sonars:{pings:u8,echoes:u8,min_mm:u16,max_mm:u16}[16]};"
    "HelloRequest=0x21{protocol_version:u16,schema_hash:u32};"
    "Goal=0x22{x_mm:i32,y_mm:i32,heading_bam:u16,flags:u8};"
    "Waypoints=0x23{flags:u8,count:u8,points:{x_mm:i32,y_mm:i32}[8]};"
    "Velocity=0x24{v_mm_s:i16,omega_mrad_s:i16,timeout_ms:u16};"
    "Mode=0x25{mode:u8};"
    "PoseCorrection=0x26{time_ms:u32,x_mm:i32,y_mm:i32,heading_bam:u16};"
    "MapSnapshotRequest=0x27{flags:u8};"
    "StripAck=0x28{strip_seq:u16};"
    "StripRestore=0x29{strip_seq:u16,origin_x_cells:i16,origin_y_cells:i16,axis:u8,"
    "length_cells:u8,cells_packed:u4[224]};"
    "Ping=0x2A{token:u32};";

/// 32-bit FNV-1a hash of the first @p len bytes of @p text (offset basis 2166136261, prime
/// 16777619), evaluable at compile time.
constexpr uint32_t fnv1a32(const char* text, size_t len) {
  uint32_t h = 2166136261u;
  for (size_t i = 0; i < len; ++i) {
    h ^= static_cast<uint8_t>(text[i]);
    h = static_cast<uint32_t>(h * 16777619u);
  }
  return h;
}

/// Hash of the message catalogue (kSchemaText without its terminating NUL), sent in Hello.
constexpr uint32_t kSchemaHash = fnv1a32(kSchemaText, sizeof(kSchemaText) - 1);

/// Outcome of the handshake check: which of the peer's identifiers differs from this build's.
enum class PeerCheck : uint8_t { Ok = 0, ProtocolVersion = 1, SchemaHash = 2 };

/// Compares a peer's @p protocol_version and @p schema_hash (from Hello or HelloRequest) with
/// kProtocolVersion and kSchemaHash. Returns PeerCheck::ProtocolVersion when the versions differ
/// (reported first: it explains a hash difference too), else PeerCheck::SchemaHash when the hashes
/// differ, else PeerCheck::Ok.
constexpr PeerCheck check_peer(uint16_t protocol_version, uint32_t schema_hash) {
  return protocol_version != kProtocolVersion ? PeerCheck::ProtocolVersion
         : schema_hash != kSchemaHash         ? PeerCheck::SchemaHash
                                              : PeerCheck::Ok;
}

}  // namespace proto
}  // namespace hm
