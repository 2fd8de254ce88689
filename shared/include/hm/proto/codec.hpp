/// @file
/// Payload encode/decode of every message in messages.hpp: explicit little-endian, fields in
/// declaration order, arrays sent only up to their count (`count`, `length_cells`). The exact byte
/// layout of each message is kSchemaText in messages.hpp and the table in shared/README.md.
///
/// Decoding validates structure, never reads outside the given bytes, and leaves the message
/// fully defined (unused array entries zero) when it succeeds. Failures:
///   Status::BadLength  payload shorter or longer than the message's layout (or than its count
///                      implies), or a count above the array capacity;
///   Status::Invalid    a field outside its domain (unknown RobotMode, StripAxis, zero-length
///   strip,
///                      non-zero padding nibble);
///   (decode_message() in frame.hpp adds Status::BadType when the frame holds another message.)
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "hm/proto/messages.hpp"
#include "hm/proto/wire.hpp"
#include "hm/status.hpp"

namespace hm {
namespace proto {

/// @name Field writers: append the payload of @p m to @p w (check w.ok() afterwards). Array counts
/// above capacity are clamped to the capacity; unused high nibbles of strips are sent as 0.
/// @{
void write_payload(Writer& w, const Hello& m);
void write_payload(Writer& w, const Telemetry& m);
void write_payload(Writer& w, const SonarScan& m);
void write_payload(Writer& w, const GridDelta& m);
void write_payload(Writer& w, const GridStrip& m);
void write_payload(Writer& w, const StatusLog& m);
void write_payload(Writer& w, const Ack& m);
void write_payload(Writer& w, const Pong& m);
void write_payload(Writer& w, const SonarMounts& m);
void write_payload(Writer& w, const SelfTestReport& m);
void write_payload(Writer& w, const HelloRequest& m);
void write_payload(Writer& w, const Goal& m);
void write_payload(Writer& w, const Waypoints& m);
void write_payload(Writer& w, const Velocity& m);
void write_payload(Writer& w, const Mode& m);
void write_payload(Writer& w, const PoseCorrection& m);
void write_payload(Writer& w, const MapSnapshotRequest& m);
void write_payload(Writer& w, const StripAck& m);
void write_payload(Writer& w, const StripRestore& m);
void write_payload(Writer& w, const Ping& m);
/// @}

/// @name Field writers from a message's parts, for a sender that keeps them in its own smaller
/// layout (the firmware: a strip in its queue, a scan batch of a few readings) and would otherwise
/// need the whole message on its stack. The same bytes as write_payload() of the message with those
/// fields; counts must not exceed the message's capacity (kMaxCells, kMaxReadings).
/// @{
/// GridStrip: @p length_cells cells packed two per byte at @p cells_packed ((length_cells + 1) / 2
/// bytes; an odd strip's unused high nibble is sent as 0).
void write_grid_strip(Writer& w, uint16_t strip_seq, int16_t origin_x_cells, int16_t origin_y_cells,
                      uint8_t axis, uint8_t length_cells, const uint8_t* cells_packed);
/// SonarScan: @p count readings at @p readings.
void write_sonar_scan(Writer& w, uint32_t time_ms, int32_t x_mm, int32_t y_mm, uint16_t heading_bam,
                      uint8_t count, const SonarReading* readings);
/// GridDelta: @p count cells at @p cells.
void write_grid_delta(Writer& w, int16_t origin_x_cells, int16_t origin_y_cells, uint8_t count,
                      const CellValue* cells);
/// @}

/// @name Payload decoders: parse exactly @p len bytes at @p buf into @p out. Return Status::Ok, or
/// BadLength / Invalid as in the file comment (then *out is unspecified but fully written).
/// @{
Status decode_payload(const uint8_t* buf, size_t len, Hello* out);
Status decode_payload(const uint8_t* buf, size_t len, Telemetry* out);
Status decode_payload(const uint8_t* buf, size_t len, SonarScan* out);
Status decode_payload(const uint8_t* buf, size_t len, GridDelta* out);
Status decode_payload(const uint8_t* buf, size_t len, GridStrip* out);
Status decode_payload(const uint8_t* buf, size_t len, StatusLog* out);
Status decode_payload(const uint8_t* buf, size_t len, Ack* out);
Status decode_payload(const uint8_t* buf, size_t len, Pong* out);
Status decode_payload(const uint8_t* buf, size_t len, SonarMounts* out);
Status decode_payload(const uint8_t* buf, size_t len, SelfTestReport* out);
Status decode_payload(const uint8_t* buf, size_t len, HelloRequest* out);
Status decode_payload(const uint8_t* buf, size_t len, Goal* out);
Status decode_payload(const uint8_t* buf, size_t len, Waypoints* out);
Status decode_payload(const uint8_t* buf, size_t len, Velocity* out);
Status decode_payload(const uint8_t* buf, size_t len, Mode* out);
Status decode_payload(const uint8_t* buf, size_t len, PoseCorrection* out);
Status decode_payload(const uint8_t* buf, size_t len, MapSnapshotRequest* out);
Status decode_payload(const uint8_t* buf, size_t len, StripAck* out);
Status decode_payload(const uint8_t* buf, size_t len, StripRestore* out);
Status decode_payload(const uint8_t* buf, size_t len, Ping* out);
/// @}

/// Encodes @p m into @p buf (capacity @p cap_bytes); stores the payload size in @p *len_bytes.
/// Returns Status::Ok, or Status::Full when the payload does not fit (then *len_bytes = 0).
template <typename M>
Status encode_payload(const M& m, uint8_t* buf, size_t cap_bytes, size_t* len_bytes) {
  Writer w(buf, cap_bytes);
  write_payload(w, m);
  *len_bytes = w.ok() ? w.size() : 0;
  return w.ok() ? Status::Ok : Status::Full;
}

/// Largest encoded payload of message type @p t in bytes (arrays full), 0 for an unknown type.
constexpr size_t max_payload_bytes(MsgType t) {
  switch (t) {
    case MsgType::Hello:
      return 35;
    case MsgType::Telemetry:
      return 33;
    case MsgType::SonarScan:
      return 15 + 5 * SonarScan::kMaxReadings;
    case MsgType::GridDelta:
      return 5 + 3 * GridDelta::kMaxCells;
    case MsgType::GridStrip:
      return 8 + GridStrip::kMaxPackedBytes;
    case MsgType::StatusLog:
      return 26;
    case MsgType::Ack:
      return 3;
    case MsgType::Pong:
      return 8;
    case MsgType::SonarMounts:
      return 11;
    case MsgType::SelfTestReport:
      return 22 + 6 * SelfTestReport::kMaxSonars;
    case MsgType::HelloRequest:
      return 6;
    case MsgType::Goal:
      return 11;
    case MsgType::Waypoints:
      return 2 + 8 * Waypoints::kMaxPoints;
    case MsgType::Velocity:
      return 6;
    case MsgType::Mode:
      return 1;
    case MsgType::PoseCorrection:
      return 14;
    case MsgType::MapSnapshotRequest:
      return 1;
    case MsgType::StripAck:
      return 2;
    case MsgType::StripRestore:
      return 8 + StripRestore::kMaxPackedBytes;
    case MsgType::Ping:
      return 4;
  }
  return 0;
}

/// Name of @p t as in kSchemaText ("Hello", ...), or "?" for a value outside the catalogue.
const char* msg_type_name(MsgType t);

}  // namespace proto
}  // namespace hm
