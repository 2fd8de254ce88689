/// @file
/// Field-by-field little-endian payload codecs of the message catalogue (layouts: kSchemaText).
#include "hm/proto/codec.hpp"

#include <string.h>

namespace hm {
namespace proto {

namespace {

// Every message fits a frame; checked here once for the whole catalogue.
constexpr bool all_fit() {
  for (size_t i = 0; i < kMsgTypeCount; ++i) {
    if (max_payload_bytes(kAllMsgTypes[i]) == 0 ||
        max_payload_bytes(kAllMsgTypes[i]) > kMaxPayloadBytes) {
      return false;
    }
  }
  return true;
}
static_assert(all_fit(), "every payload must fit kMaxPayloadBytes");

// Exact-length check shared by every decoder: all bytes consumed, none missing.
Status finish(const Reader& r) {
  if (!r.ok() || r.remaining() != 0) return Status::BadLength;
  return Status::Ok;
}

template <typename T>
void zero(T* out) {
  memset(static_cast<void*>(out), 0, sizeof(T));
}

size_t clamp_count(size_t count, size_t cap) {
  return count < cap ? count : cap;
}

size_t packed_bytes(size_t cells) {
  return (cells + 1u) / 2u;
}

// GridStrip and StripRestore share one layout.
template <typename S>
void write_strip(Writer& w, const S& m) {
  write_grid_strip(w, m.strip_seq, m.origin_x_cells, m.origin_y_cells, m.axis,
                   static_cast<uint8_t>(clamp_count(m.length_cells, S::kMaxCells)), m.cells_packed);
}

template <typename S>
Status read_strip(const uint8_t* buf, size_t len, S* out) {
  zero(out);
  Reader r(buf, len);
  out->strip_seq = r.get_u16();
  out->origin_x_cells = r.get_i16();
  out->origin_y_cells = r.get_i16();
  out->axis = r.get_u8();
  out->length_cells = r.get_u8();
  if (!r.ok()) return Status::BadLength;
  const size_t cells = out->length_cells;
  if (cells > S::kMaxCells || r.remaining() != packed_bytes(cells)) return Status::BadLength;
  r.get_bytes(out->cells_packed, packed_bytes(cells));
  const Status s = finish(r);
  if (s != Status::Ok) return s;
  if (out->axis > static_cast<uint8_t>(StripAxis::Column) || cells == 0) return Status::Invalid;
  if ((cells & 1u) != 0 && (out->cells_packed[cells / 2] & 0xF0u) != 0) return Status::Invalid;
  return Status::Ok;
}

}  // namespace

void write_grid_strip(Writer& w, uint16_t strip_seq, int16_t origin_x_cells, int16_t origin_y_cells,
                      uint8_t axis, uint8_t length_cells, const uint8_t* cells_packed) {
  w.put_u16(strip_seq);
  w.put_i16(origin_x_cells);
  w.put_i16(origin_y_cells);
  w.put_u8(axis);
  w.put_u8(length_cells);
  const size_t n = packed_bytes(length_cells);
  for (size_t i = 0; i < n; ++i) {
    const bool half = (length_cells & 1u) != 0 && i + 1 == n;
    w.put_u8(half ? static_cast<uint8_t>(cells_packed[i] & 0x0Fu) : cells_packed[i]);
  }
}

// ------------------------------------------------------------------ firmware -> bridge

void write_payload(Writer& w, const Hello& m) {
  w.put_u16(m.protocol_version);
  w.put_u32(m.schema_hash);
  w.put_u8(m.mcu_id);
  for (size_t i = 0; i < Hello::kBoardNameBytes; ++i)
    w.put_u8(static_cast<uint8_t>(m.board_name[i]));
  w.put_u16(m.grid_w_cells);
  w.put_u16(m.grid_h_cells);
  w.put_u16(m.cell_mm);
  w.put_u8(m.count_max);
  w.put_u8(m.sonar_count);
  w.put_u32(m.build_id);
  w.put_u8(m.reset_cause_flags);
  w.put_u16(m.last_assert_id);
  w.put_u8(m.strip_epoch);
}

Status decode_payload(const uint8_t* buf, size_t len, Hello* out) {
  Reader r(buf, len);
  out->protocol_version = r.get_u16();
  out->schema_hash = r.get_u32();
  out->mcu_id = r.get_u8();
  for (size_t i = 0; i < Hello::kBoardNameBytes; ++i)
    out->board_name[i] = static_cast<char>(r.get_u8());
  out->grid_w_cells = r.get_u16();
  out->grid_h_cells = r.get_u16();
  out->cell_mm = r.get_u16();
  out->count_max = r.get_u8();
  out->sonar_count = r.get_u8();
  out->build_id = r.get_u32();
  out->reset_cause_flags = r.get_u8();
  out->last_assert_id = r.get_u16();
  out->strip_epoch = r.get_u8();
  return finish(r);
}

void write_payload(Writer& w, const Telemetry& m) {
  w.put_u32(m.time_ms);
  w.put_i32(m.x_mm);
  w.put_i32(m.y_mm);
  w.put_u16(m.heading_bam);
  w.put_i32(m.enc_left_counts);
  w.put_i32(m.enc_right_counts);
  w.put_i16(m.motor_left_permille);
  w.put_i16(m.motor_right_permille);
  w.put_u8(m.behaviour_id);
  w.put_u8(m.mode);
  w.put_u8(m.obstacle_flags);
  w.put_i16(m.v_mm_s);
  w.put_i16(m.omega_mrad_s);
}

Status decode_payload(const uint8_t* buf, size_t len, Telemetry* out) {
  Reader r(buf, len);
  out->time_ms = r.get_u32();
  out->x_mm = r.get_i32();
  out->y_mm = r.get_i32();
  out->heading_bam = r.get_u16();
  out->enc_left_counts = r.get_i32();
  out->enc_right_counts = r.get_i32();
  out->motor_left_permille = r.get_i16();
  out->motor_right_permille = r.get_i16();
  out->behaviour_id = r.get_u8();
  out->mode = r.get_u8();
  out->obstacle_flags = r.get_u8();
  out->v_mm_s = r.get_i16();
  out->omega_mrad_s = r.get_i16();
  return finish(r);
}

void write_sonar_scan(Writer& w, uint32_t time_ms, int32_t x_mm, int32_t y_mm, uint16_t heading_bam,
                      uint8_t count, const SonarReading* readings) {
  w.put_u32(time_ms);
  w.put_i32(x_mm);
  w.put_i32(y_mm);
  w.put_u16(heading_bam);
  w.put_u8(count);
  for (size_t i = 0; i < count; ++i) {
    w.put_u8(readings[i].sensor_index);
    w.put_u16(readings[i].range_mm);
    w.put_u8(readings[i].status);
    w.put_u8(readings[i].dt_ms);
  }
}

void write_payload(Writer& w, const SonarScan& m) {
  write_sonar_scan(w, m.time_ms, m.x_mm, m.y_mm, m.heading_bam,
                   static_cast<uint8_t>(clamp_count(m.count, SonarScan::kMaxReadings)), m.readings);
}

Status decode_payload(const uint8_t* buf, size_t len, SonarScan* out) {
  zero(out);
  Reader r(buf, len);
  out->time_ms = r.get_u32();
  out->x_mm = r.get_i32();
  out->y_mm = r.get_i32();
  out->heading_bam = r.get_u16();
  out->count = r.get_u8();
  if (!r.ok() || out->count > SonarScan::kMaxReadings || r.remaining() != 5u * out->count) {
    return Status::BadLength;
  }
  for (size_t i = 0; i < out->count; ++i) {
    out->readings[i].sensor_index = r.get_u8();
    out->readings[i].range_mm = r.get_u16();
    out->readings[i].status = r.get_u8();
    out->readings[i].dt_ms = r.get_u8();
  }
  return finish(r);
}

void write_grid_delta(Writer& w, int16_t origin_x_cells, int16_t origin_y_cells, uint8_t count,
                      const CellValue* cells) {
  w.put_i16(origin_x_cells);
  w.put_i16(origin_y_cells);
  w.put_u8(count);
  for (size_t i = 0; i < count; ++i) {
    w.put_u16(cells[i].cell_index);
    w.put_u8(cells[i].value);
  }
}

void write_payload(Writer& w, const GridDelta& m) {
  write_grid_delta(w, m.origin_x_cells, m.origin_y_cells,
                   static_cast<uint8_t>(clamp_count(m.count, GridDelta::kMaxCells)), m.cells);
}

Status decode_payload(const uint8_t* buf, size_t len, GridDelta* out) {
  zero(out);
  Reader r(buf, len);
  out->origin_x_cells = r.get_i16();
  out->origin_y_cells = r.get_i16();
  out->count = r.get_u8();
  if (!r.ok() || out->count > GridDelta::kMaxCells || r.remaining() != 3u * out->count) {
    return Status::BadLength;
  }
  for (size_t i = 0; i < out->count; ++i) {
    out->cells[i].cell_index = r.get_u16();
    out->cells[i].value = r.get_u8();
  }
  return finish(r);
}

void write_payload(Writer& w, const GridStrip& m) {
  write_strip(w, m);
}

Status decode_payload(const uint8_t* buf, size_t len, GridStrip* out) {
  return read_strip(buf, len, out);
}

void write_payload(Writer& w, const StatusLog& m) {
  w.put_u32(m.time_ms);
  w.put_u16(m.event_id);
  w.put_i32(m.value);
  w.put_u16(m.free_stack_bytes);
  w.put_u16(m.loop_overruns);
  w.put_u16(m.worst_tick_us);
  w.put_u16(m.rejected_readings);
  w.put_u16(m.rx_crc_errors);
  w.put_u16(m.rx_seq_gaps);
  w.put_u16(m.rx_framing_errors);
  w.put_u16(m.tx_dropped_frames);
}

Status decode_payload(const uint8_t* buf, size_t len, StatusLog* out) {
  Reader r(buf, len);
  out->time_ms = r.get_u32();
  out->event_id = r.get_u16();
  out->value = r.get_i32();
  out->free_stack_bytes = r.get_u16();
  out->loop_overruns = r.get_u16();
  out->worst_tick_us = r.get_u16();
  out->rejected_readings = r.get_u16();
  out->rx_crc_errors = r.get_u16();
  out->rx_seq_gaps = r.get_u16();
  out->rx_framing_errors = r.get_u16();
  out->tx_dropped_frames = r.get_u16();
  return finish(r);
}

void write_payload(Writer& w, const Ack& m) {
  w.put_u8(m.acked_type);
  w.put_u8(m.acked_seq);
  w.put_u8(m.result);
}

Status decode_payload(const uint8_t* buf, size_t len, Ack* out) {
  Reader r(buf, len);
  out->acked_type = r.get_u8();
  out->acked_seq = r.get_u8();
  out->result = r.get_u8();
  return finish(r);
}

void write_payload(Writer& w, const Pong& m) {
  w.put_u32(m.token);
  w.put_u32(m.time_ms);
}

Status decode_payload(const uint8_t* buf, size_t len, Pong* out) {
  Reader r(buf, len);
  out->token = r.get_u32();
  out->time_ms = r.get_u32();
  return finish(r);
}

// ------------------------------------------------------------------ bridge -> firmware

void write_payload(Writer& w, const HelloRequest& m) {
  w.put_u16(m.protocol_version);
  w.put_u32(m.schema_hash);
}

Status decode_payload(const uint8_t* buf, size_t len, HelloRequest* out) {
  Reader r(buf, len);
  out->protocol_version = r.get_u16();
  out->schema_hash = r.get_u32();
  return finish(r);
}

void write_payload(Writer& w, const Goal& m) {
  w.put_i32(m.x_mm);
  w.put_i32(m.y_mm);
  w.put_u16(m.heading_bam);
  w.put_u8(m.flags);
}

Status decode_payload(const uint8_t* buf, size_t len, Goal* out) {
  Reader r(buf, len);
  out->x_mm = r.get_i32();
  out->y_mm = r.get_i32();
  out->heading_bam = r.get_u16();
  out->flags = r.get_u8();
  return finish(r);
}

void write_payload(Writer& w, const Waypoints& m) {
  w.put_u8(m.flags);
  const size_t n = clamp_count(m.count, Waypoints::kMaxPoints);
  w.put_u8(static_cast<uint8_t>(n));
  for (size_t i = 0; i < n; ++i) {
    w.put_i32(m.points[i].x_mm);
    w.put_i32(m.points[i].y_mm);
  }
}

Status decode_payload(const uint8_t* buf, size_t len, Waypoints* out) {
  zero(out);
  Reader r(buf, len);
  out->flags = r.get_u8();
  out->count = r.get_u8();
  if (!r.ok() || out->count > Waypoints::kMaxPoints || r.remaining() != 8u * out->count) {
    return Status::BadLength;
  }
  for (size_t i = 0; i < out->count; ++i) {
    out->points[i].x_mm = r.get_i32();
    out->points[i].y_mm = r.get_i32();
  }
  return finish(r);
}

void write_payload(Writer& w, const Velocity& m) {
  w.put_i16(m.v_mm_s);
  w.put_i16(m.omega_mrad_s);
  w.put_u16(m.timeout_ms);
}

Status decode_payload(const uint8_t* buf, size_t len, Velocity* out) {
  Reader r(buf, len);
  out->v_mm_s = r.get_i16();
  out->omega_mrad_s = r.get_i16();
  out->timeout_ms = r.get_u16();
  return finish(r);
}

void write_payload(Writer& w, const Mode& m) {
  w.put_u8(m.mode);
}

Status decode_payload(const uint8_t* buf, size_t len, Mode* out) {
  Reader r(buf, len);
  out->mode = r.get_u8();
  const Status s = finish(r);
  if (s != Status::Ok) return s;
  return out->mode <= static_cast<uint8_t>(RobotMode::SelfTest) ? Status::Ok : Status::Invalid;
}

void write_payload(Writer& w, const PoseCorrection& m) {
  w.put_u32(m.time_ms);
  w.put_i32(m.x_mm);
  w.put_i32(m.y_mm);
  w.put_u16(m.heading_bam);
}

Status decode_payload(const uint8_t* buf, size_t len, PoseCorrection* out) {
  Reader r(buf, len);
  out->time_ms = r.get_u32();
  out->x_mm = r.get_i32();
  out->y_mm = r.get_i32();
  out->heading_bam = r.get_u16();
  return finish(r);
}

void write_payload(Writer& w, const MapSnapshotRequest& m) {
  w.put_u8(m.flags);
}

Status decode_payload(const uint8_t* buf, size_t len, MapSnapshotRequest* out) {
  Reader r(buf, len);
  out->flags = r.get_u8();
  return finish(r);
}

void write_payload(Writer& w, const StripAck& m) {
  w.put_u16(m.strip_seq);
}

Status decode_payload(const uint8_t* buf, size_t len, StripAck* out) {
  Reader r(buf, len);
  out->strip_seq = r.get_u16();
  return finish(r);
}

void write_payload(Writer& w, const StripRestore& m) {
  write_strip(w, m);
}

Status decode_payload(const uint8_t* buf, size_t len, StripRestore* out) {
  return read_strip(buf, len, out);
}

void write_payload(Writer& w, const Ping& m) {
  w.put_u32(m.token);
}

Status decode_payload(const uint8_t* buf, size_t len, Ping* out) {
  Reader r(buf, len);
  out->token = r.get_u32();
  return finish(r);
}

void write_payload(Writer& w, const SonarMounts& m) {
  w.put_u8(m.count);
  w.put_i16(m.origin_x_mm);
  w.put_i16(m.origin_y_mm);
  w.put_u16(m.radius_mm);
  w.put_u16(m.first_bearing_bam);
  w.put_u16(m.step_bam);
}

Status decode_payload(const uint8_t* buf, size_t len, SonarMounts* out) {
  Reader r(buf, len);
  out->count = r.get_u8();
  out->origin_x_mm = r.get_i16();
  out->origin_y_mm = r.get_i16();
  out->radius_mm = r.get_u16();
  out->first_bearing_bam = r.get_u16();
  out->step_bam = r.get_u16();
  return finish(r);
}

void write_payload(Writer& w, const SelfTestReport& m) {
  w.put_u8(m.flags);
  for (size_t i = 0; i < 4; ++i) w.put_i16(m.run_counts[i / 2][i % 2]);
  for (size_t i = 0; i < 6; ++i) w.put_u16(i < 3 ? m.adc_min_counts[i] : m.adc_max_counts[i - 3]);
  const size_t n = clamp_count(m.count, SelfTestReport::kMaxSonars);
  w.put_u8(static_cast<uint8_t>(n));
  for (size_t i = 0; i < n; ++i) {
    w.put_u8(m.sonars[i].pings);
    w.put_u8(m.sonars[i].echoes);
    w.put_u16(m.sonars[i].min_mm);
    w.put_u16(m.sonars[i].max_mm);
  }
}

Status decode_payload(const uint8_t* buf, size_t len, SelfTestReport* out) {
  zero(out);
  Reader r(buf, len);
  out->flags = r.get_u8();
  for (size_t i = 0; i < 4; ++i) out->run_counts[i / 2][i % 2] = r.get_i16();
  for (size_t i = 0; i < 3; ++i) out->adc_min_counts[i] = r.get_u16();
  for (size_t i = 0; i < 3; ++i) out->adc_max_counts[i] = r.get_u16();
  out->count = r.get_u8();
  if (!r.ok() || out->count > SelfTestReport::kMaxSonars || r.remaining() != 6u * out->count) {
    return Status::BadLength;
  }
  for (size_t i = 0; i < out->count; ++i) {
    out->sonars[i].pings = r.get_u8();
    out->sonars[i].echoes = r.get_u8();
    out->sonars[i].min_mm = r.get_u16();
    out->sonars[i].max_mm = r.get_u16();
  }
  return finish(r);
}

const char* msg_type_name(MsgType t) {
  switch (t) {
    case MsgType::Hello:
      return "Hello";
    case MsgType::Telemetry:
      return "Telemetry";
    case MsgType::SonarScan:
      return "SonarScan";
    case MsgType::GridDelta:
      return "GridDelta";
    case MsgType::GridStrip:
      return "GridStrip";
    case MsgType::StatusLog:
      return "StatusLog";
    case MsgType::Ack:
      return "Ack";
    case MsgType::Pong:
      return "Pong";
    case MsgType::SonarMounts:
      return "SonarMounts";
    case MsgType::SelfTestReport:
      return "SelfTestReport";
    case MsgType::HelloRequest:
      return "HelloRequest";
    case MsgType::Goal:
      return "Goal";
    case MsgType::Waypoints:
      return "Waypoints";
    case MsgType::Velocity:
      return "Velocity";
    case MsgType::Mode:
      return "Mode";
    case MsgType::PoseCorrection:
      return "PoseCorrection";
    case MsgType::MapSnapshotRequest:
      return "MapSnapshotRequest";
    case MsgType::StripAck:
      return "StripAck";
    case MsgType::StripRestore:
      return "StripRestore";
    case MsgType::Ping:
      return "Ping";
  }
  return "?";
}

}  // namespace proto
}  // namespace hm
