/// @file
/// Frame assembly (header, CRC, in-place COBS, delimiter) and validation of decoded frames.
#include "hm/proto/frame.hpp"

#include "hm/proto/crc.hpp"

namespace hm {
namespace proto {

Status finish_frame(MsgType type, uint8_t seq, size_t payload_bytes, uint8_t* out, size_t cap_bytes,
                    size_t* wire_bytes) {
  return finish_frame(type, seq, payload_bytes, ByteSpan{out, kNoWrap, 0}, cap_bytes, wire_bytes);
}

Status finish_frame(MsgType type, uint8_t seq, size_t payload_bytes, ByteSpan out, size_t cap_bytes,
                    size_t* wire_bytes) {
  *wire_bytes = 0;
  if (payload_bytes > kMaxPayloadBytes) return Status::BadLength;
  const size_t raw_bytes = kFrameHeaderBytes + payload_bytes + kFrameCrcBytes;
  if (cap_bytes < raw_bytes + 2) return Status::Full;  // + COBS code byte + delimiter
  // out[0] is the first COBS code byte, out[1 .. raw_bytes] the raw frame.
  out[1] = static_cast<uint8_t>((kFrameVersion << 6) | (static_cast<uint8_t>(type) & 0x3Fu));
  out[2] = seq;
  uint16_t crc = kCrc16Init;
  for (size_t i = 1; i <= kFrameHeaderBytes + payload_bytes; ++i) crc = crc16_update(crc, out[i]);
  out[1 + kFrameHeaderBytes + payload_bytes] = static_cast<uint8_t>(crc & 0xFFu);
  out[2 + kFrameHeaderBytes + payload_bytes] = static_cast<uint8_t>(crc >> 8);
  cobs_encode_in_place(out, raw_bytes);
  out[raw_bytes + 1] = kFrameDelimiter;
  *wire_bytes = raw_bytes + 2;
  return Status::Ok;
}

Status encode_frame(MsgType type, PayloadWriter write, const void* msg, uint8_t seq, ByteSpan out,
                    size_t cap_bytes, size_t* wire_bytes) {
  *wire_bytes = 0;
  if (cap_bytes < kPayloadOffsetInWire + kFrameCrcBytes + 1) return Status::Full;
  const size_t room = cap_bytes - kPayloadOffsetInWire - kFrameCrcBytes - 1;
  ByteSpan payload = out;
  payload.start = (out.start + kPayloadOffsetInWire) & out.mask;
  Writer w(payload, room < kMaxPayloadBytes ? room : kMaxPayloadBytes);
  write(w, msg);
  if (!w.ok()) return Status::Full;
  return finish_frame(type, seq, w.size(), out, cap_bytes, wire_bytes);
}

Status encode_raw_frame(MsgType type, uint8_t seq, const uint8_t* payload, size_t payload_bytes,
                        uint8_t* out, size_t cap_bytes, size_t* wire_bytes) {
  *wire_bytes = 0;
  if (payload_bytes > kMaxPayloadBytes) return Status::BadLength;
  if (cap_bytes < kPayloadOffsetInWire + payload_bytes + kFrameCrcBytes + 1) return Status::Full;
  for (size_t i = 0; i < payload_bytes; ++i) out[kPayloadOffsetInWire + i] = payload[i];
  return finish_frame(type, seq, payload_bytes, out, cap_bytes, wire_bytes);
}

Status parse_frame(const uint8_t* raw, size_t raw_bytes, Frame* out) {
  if (raw_bytes < kFrameHeaderBytes + kFrameCrcBytes || raw_bytes > kMaxRawFrameBytes) {
    return Status::BadLength;
  }
  const size_t body = raw_bytes - kFrameCrcBytes;
  // Shift as uint16_t (unsigned int on AVR, int on x86): never a shift into a 16-bit int's sign.
  const uint16_t sent =
      static_cast<uint16_t>(raw[body] | (static_cast<uint16_t>(raw[body + 1]) << 8));
  if (crc16(raw, body) != sent) return Status::BadCrc;
  if ((raw[0] >> 6) != kFrameVersion) return Status::Mismatch;
  const uint8_t type = static_cast<uint8_t>(raw[0] & 0x3Fu);
  if (!is_known_msg_type(type)) return Status::BadType;
  out->type = static_cast<MsgType>(type);
  out->seq = raw[1];
  out->payload_bytes = static_cast<uint8_t>(body - kFrameHeaderBytes);
  out->payload = raw + kFrameHeaderBytes;
  return Status::Ok;
}

// Instantiated here so that the templates are compiled with the firmware flags (and for the AVR)
// by the library build itself; --gc-sections drops what a firmware does not use.
template class FrameDecoder<kDefaultDecoderBytes, uint16_t>;
#define HM_INSTANTIATE(M)                                                        \
  template Status encode_frame<M>(const M&, uint8_t, uint8_t*, size_t, size_t*); \
  template Status encode_frame<M>(const M&, uint8_t, ByteSpan, size_t, size_t*); \
  template Status FrameEncoder::encode<M>(const M&, uint8_t*, size_t, size_t*);  \
  template Status decode_message<M>(const Frame&, M*);
HM_INSTANTIATE(Hello)
HM_INSTANTIATE(Telemetry)
HM_INSTANTIATE(SonarScan)
HM_INSTANTIATE(GridDelta)
HM_INSTANTIATE(GridStrip)
HM_INSTANTIATE(StatusLog)
HM_INSTANTIATE(Ack)
HM_INSTANTIATE(Pong)
HM_INSTANTIATE(HelloRequest)
HM_INSTANTIATE(Goal)
HM_INSTANTIATE(Waypoints)
HM_INSTANTIATE(Velocity)
HM_INSTANTIATE(Mode)
HM_INSTANTIATE(PoseCorrection)
HM_INSTANTIATE(MapSnapshotRequest)
HM_INSTANTIATE(StripAck)
HM_INSTANTIATE(StripRestore)
HM_INSTANTIATE(Ping)
#undef HM_INSTANTIATE

}  // namespace proto
}  // namespace hm

// Rationale. The CRC is checked before the version and type bits so that a corrupted frame is
// always counted as a CRC error, and only a frame that arrived intact can report Mismatch or
// BadType (which then means a real sender of another version). The CRC is sent little-endian
// like every other field.
