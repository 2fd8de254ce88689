/// @file
/// Frames on the serial link (spec: shared/README.md):
///
///   wire  = COBS( raw ) 0x00
///   raw   = hdr0 seq payload[0..120] crc_lo crc_hi
///   hdr0  = (kFrameVersion << 6) | MsgType (6 bits)       seq = sender's 8-bit frame counter
///   crc   = CRC-16/CCITT-FALSE over hdr0, seq and payload, sent little-endian
///
/// Overhead per frame: 2 header + 2 CRC + 1 COBS code + 1 delimiter = 6 bytes (payloads <= 120 B,
/// so a raw frame never holds a 254-byte zero-free run and COBS adds exactly one byte).
///
/// Encoding writes straight into the caller's output buffer (no payload scratch copy), so sending
/// needs kMaxWireFrameBytes of RAM at most. Decoding is a byte-at-a-time state machine over a
/// fixed buffer owned by FrameDecoder<Capacity> (default 128 bytes: the largest raw frame is 124).
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "hm/proto/cobs.hpp"
#include "hm/proto/codec.hpp"
#include "hm/proto/messages.hpp"
#include "hm/proto/wire.hpp"
#include "hm/status.hpp"

namespace hm {
namespace proto {

/// Frame layout version in the top 2 bits of the first header byte (the catalogue version is
/// kProtocolVersion in Hello). A frame with other bits is rejected with Status::Mismatch.
constexpr uint8_t kFrameVersion = 1;
/// Header bytes (type with version bits, seq) and CRC bytes of every frame.
constexpr size_t kFrameHeaderBytes = 2;
constexpr size_t kFrameCrcBytes = 2;
/// Frame delimiter. Send one extra before the first frame after a reset or port open, so that a
/// frame cut off by the reset cannot swallow the next one.
constexpr uint8_t kFrameDelimiter = 0x00;
/// Largest decoded frame: header + payload + CRC.
constexpr size_t kMaxRawFrameBytes = kFrameHeaderBytes + kMaxPayloadBytes + kFrameCrcBytes;
/// Bytes a frame adds to its payload on the wire (header, CRC, COBS code byte, delimiter).
constexpr size_t kFrameOverheadBytes = kFrameHeaderBytes + kFrameCrcBytes + 2;
/// Largest frame on the wire, delimiter included: the output buffer size that always suffices.
constexpr size_t kMaxWireFrameBytes = kMaxPayloadBytes + kFrameOverheadBytes;
/// Default FrameDecoder capacity (decoded bytes), the AVR's budget.
constexpr size_t kDefaultDecoderBytes = 128;

static_assert(kMaxRawFrameBytes <= kCobsInPlaceMaxBytes, "one COBS code byte per frame");

/// A received frame. payload points into the decoder's buffer and stays valid until the next
/// byte is pushed into that decoder.
struct Frame {
  MsgType type;
  uint8_t seq;            ///< sender's sequence number
  uint8_t payload_bytes;  ///< 0..kMaxPayloadBytes
  const uint8_t* payload;
};

/// Offset in the output buffer where finish_frame() expects the payload (COBS code byte + header).
constexpr size_t kPayloadOffsetInWire = 1 + kFrameHeaderBytes;

/// Finishes a frame whose payload (@p payload_bytes bytes) the caller already wrote at
/// out[kPayloadOffsetInWire ...]: adds header and CRC, COBS-encodes in place and appends the
/// delimiter. @p cap_bytes is the size of @p out. Stores the wire size in *wire_bytes. Returns
/// Status::Ok, Status::BadLength when payload_bytes > kMaxPayloadBytes, or Status::Full when out
/// is too small (then *wire_bytes = 0).
Status finish_frame(MsgType type, uint8_t seq, size_t payload_bytes, uint8_t* out, size_t cap_bytes,
                    size_t* wire_bytes);
/// finish_frame() over a run that may wrap (@p out, @p cap_bytes bytes of it usable): the same
/// bytes, written in place in a ring.
Status finish_frame(MsgType type, uint8_t seq, size_t payload_bytes, ByteSpan out, size_t cap_bytes,
                    size_t* wire_bytes);

/// Encodes @p payload (@p payload_bytes bytes) as a frame of @p type and @p seq into @p out
/// (capacity @p cap_bytes); stores the wire size (delimiter included) in *wire_bytes. Returns as
/// finish_frame(). @p payload must not overlap @p out.
Status encode_raw_frame(MsgType type, uint8_t seq, const uint8_t* payload, size_t payload_bytes,
                        uint8_t* out, size_t cap_bytes, size_t* wire_bytes);

/// Encodes message @p m as one frame with sequence number @p seq into @p out (capacity
/// @p cap_bytes; kMaxWireFrameBytes always suffices). Stores the wire size in *wire_bytes.
/// Returns Status::Ok or Status::Full (out too small; *wire_bytes = 0).
template <typename M>
Status encode_frame(const M& m, uint8_t seq, uint8_t* out, size_t cap_bytes, size_t* wire_bytes) {
  return encode_frame(m, seq, ByteSpan{out, kNoWrap, 0}, cap_bytes, wire_bytes);
}

/// Writes the payload of the message at @p msg (of the type the caller knows) into @p w.
using PayloadWriter = void (*)(Writer& w, const void* msg);

/// encode_frame() of the message at @p msg, of @p type, whose payload @p write writes, into a run
/// that may wrap (@p out, @p cap_bytes bytes of it usable), e.g. the free part of a UART transmit
/// ring: the frame is built in place, with no frame buffer. The same bytes as encode_frame() into a
/// plain buffer of @p cap_bytes, and the same failures. One body for every message type.
Status encode_frame(MsgType type, PayloadWriter write, const void* msg, uint8_t seq, ByteSpan out,
                    size_t cap_bytes, size_t* wire_bytes);

/// encode_frame() of @p m into a run that may wrap (see above).
template <typename M>
Status encode_frame(const M& m, uint8_t seq, ByteSpan out, size_t cap_bytes, size_t* wire_bytes) {
  return encode_frame(
      M::kType, [](Writer& w, const void* msg) { write_payload(w, *static_cast<const M*>(msg)); },
      &m, seq, out, cap_bytes, wire_bytes);
}

/// Decodes the payload of @p f into @p out. Returns Status::BadType when f.type is not
/// M::kType, else as decode_payload().
template <typename M>
Status decode_message(const Frame& f, M* out) {
  if (f.type != M::kType) return Status::BadType;
  return decode_payload(f.payload, f.payload_bytes, out);
}

/// Sender side: owns one direction's sequence counter (starts at 0, +1 per frame encoded).
class FrameEncoder {
 public:
  FrameEncoder() : next_seq_(0) {}

  /// Encodes @p m with the next sequence number into @p out (capacity @p cap_bytes); stores the
  /// wire size in *wire_bytes. The counter advances only on Status::Ok; Status::Full otherwise.
  template <typename M>
  Status encode(const M& m, uint8_t* out, size_t cap_bytes, size_t* wire_bytes) {
    const Status s = encode_frame(m, next_seq_, out, cap_bytes, wire_bytes);
    if (s == Status::Ok) next_seq_ = static_cast<uint8_t>(next_seq_ + 1u);
    return s;
  }
  /// Sequence number the next frame will carry.
  uint8_t next_seq() const { return next_seq_; }
  /// Restarts at 0 (after a reset; the receiver resynchronises on Hello / HelloRequest anyway).
  void reset() { next_seq_ = 0; }

 private:
  uint8_t next_seq_;
};

/// Checks a decoded (un-stuffed) frame of @p raw_bytes bytes at @p raw: size, CRC, frame version,
/// known type. On Status::Ok fills *out (payload points into raw). Failures: Status::BadLength
/// (shorter than header + CRC or longer than kMaxRawFrameBytes), Status::BadCrc,
/// Status::Mismatch (frame version bits), Status::BadType (unknown message type).
Status parse_frame(const uint8_t* raw, size_t raw_bytes, Frame* out);

/// Link statistics of one FrameDecoder. Counters saturate at their maximum.
template <typename Counter>
struct LinkCounters {
  Counter frames_ok;        ///< frames delivered (duplicates excluded)
  Counter crc_errors;       ///< frames with a bad CRC
  Counter oversize_frames;  ///< frames longer than the decoder buffer
  Counter framing_errors;   ///< truncated COBS blocks, too short / too long frames
  Counter version_errors;   ///< frames with other frame-version bits
  Counter type_errors;      ///< valid CRC but unknown message type
  Counter seq_gaps;         ///< times a sequence number was skipped
  Counter frames_lost;      ///< frames missing according to the sequence numbers
  Counter duplicates;       ///< frames repeating the previous sequence number (dropped)
  Counter resyncs;          ///< rejected frames of any kind (the decoder resynchronised after each)
};

/// Streaming frame receiver with a fixed buffer of @p Capacity decoded bytes. Feed it every byte
/// from the line; it re-synchronises on the next 0x00 after any garbage.
///
/// Sequence rule: each delivered frame should carry the previous one's seq + 1 (mod 256). A gap
/// is counted (frames_lost += distance - 1) and the frame is still delivered; a frame repeating
/// the previous seq is a duplicate and dropped. Hello and HelloRequest frames restart the
/// expectation (the sender has reset) and are never counted as gaps.
template <size_t Capacity = kDefaultDecoderBytes, typename Counter = uint16_t>
class FrameDecoder {
  static_assert(Capacity >= kFrameHeaderBytes + kFrameCrcBytes, "room for an empty frame");

 public:
  FrameDecoder() : have_seq_(false), last_seq_(0), counters_() { cobs_rx_reset(&rx_); }

  /// Feeds one received @p byte. Returns Status::Ok with *out filled when it completed a valid new
  /// frame (out->payload valid until the next push); Status::Empty when no frame is ready (also
  /// for a dropped duplicate); or the reason a completed frame was rejected: Status::BadCrc,
  /// Status::Full (oversize), Status::BadLength, Status::Mismatch, Status::BadType.
  Status push(uint8_t byte, Frame* out) {
    Status s = cobs_rx_push(&rx_, buf_, Capacity, byte);
    if (s == Status::Empty) return s;
    if (s == Status::Ok) s = parse_frame(buf_, rx_.size_bytes, out);
    switch (s) {
      case Status::Ok:
        return track_seq(out);
      case Status::BadCrc:
        inc(&counters_.crc_errors);
        break;
      case Status::Full:
        inc(&counters_.oversize_frames);
        break;
      case Status::Mismatch:
        inc(&counters_.version_errors);
        break;
      case Status::BadType:
        inc(&counters_.type_errors);
        break;
      default:
        inc(&counters_.framing_errors);
        break;
    }
    inc(&counters_.resyncs);
    return s;
  }

  /// Forgets the sequence history (e.g. after reopening the port). Counters are kept.
  void reset_sequence() { have_seq_ = false; }
  /// Drops any partial frame and forgets the sequence history. Counters are kept.
  void reset() {
    cobs_rx_reset(&rx_);
    have_seq_ = false;
  }
  /// Statistics since construction or clear_counters().
  const LinkCounters<Counter>& counters() const { return counters_; }
  /// Zeroes all counters.
  void clear_counters() { counters_ = LinkCounters<Counter>(); }

 private:
  static void inc(Counter* c) {
    if (static_cast<Counter>(*c + 1u) != 0) *c = static_cast<Counter>(*c + 1u);
  }
  static void add(Counter* c, uint8_t n) {
    const Counter max = static_cast<Counter>(~static_cast<Counter>(0));
    *c = static_cast<Counter>(max - *c) < static_cast<Counter>(n) ? max
                                                                  : static_cast<Counter>(*c + n);
  }

  Status track_seq(const Frame* f) {
    const bool handshake = f->type == MsgType::Hello || f->type == MsgType::HelloRequest;
    if (have_seq_ && !handshake) {
      if (f->seq == last_seq_) {
        inc(&counters_.duplicates);
        return Status::Empty;
      }
      const uint8_t lost = static_cast<uint8_t>(f->seq - last_seq_ - 1);  // mod 256
      if (lost != 0) {
        inc(&counters_.seq_gaps);
        add(&counters_.frames_lost, lost);
      }
    }
    have_seq_ = true;
    last_seq_ = f->seq;
    inc(&counters_.frames_ok);
    return Status::Ok;
  }

  CobsRxState rx_;
  bool have_seq_;
  uint8_t last_seq_;
  LinkCounters<Counter> counters_;
  uint8_t buf_[Capacity];
};

}  // namespace proto
}  // namespace hm
