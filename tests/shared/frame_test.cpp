// Frame encoding (hand-built expected bytes), the 6-byte overhead, and the stream decoder's
// sequence, duplicate, handshake, oversize, version and type handling.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "hm/proto/frame.hpp"
#include "proto_test_support.hpp"

using namespace hm::proto;
using hm::Status;
using hm_test::Bytes;

namespace {

// Builds the expected wire bytes of a frame from the spec with the test's own CRC and COBS.
Bytes expected_wire(uint8_t hdr0, uint8_t seq, const Bytes& payload) {
  Bytes raw = {hdr0, seq};
  raw.insert(raw.end(), payload.begin(), payload.end());
  const uint16_t crc = hm_test::crc16_bitwise(raw.data(), raw.size());
  raw.push_back(static_cast<uint8_t>(crc & 0xFF));
  raw.push_back(static_cast<uint8_t>(crc >> 8));
  Bytes wire = hm_test::cobs_encode_reference(raw);
  wire.push_back(0);
  return wire;
}

template <typename M>
Bytes wire_of(const M& m, uint8_t seq) {
  Bytes out(kMaxWireFrameBytes);
  size_t n = 0;
  EXPECT_EQ(encode_frame(m, seq, out.data(), out.size(), &n), Status::Ok);
  out.resize(n);
  return out;
}

template <typename D>
std::vector<Frame> feed(D& dec, const Bytes& wire, std::vector<Bytes>* payloads = nullptr,
                        std::vector<Status>* errors = nullptr) {
  std::vector<Frame> frames;
  for (uint8_t b : wire) {
    Frame f;
    const Status s = dec.push(b, &f);
    if (s == Status::Ok) {
      frames.push_back(f);
      if (payloads) payloads->emplace_back(f.payload, f.payload + f.payload_bytes);
    } else if (s != Status::Empty && errors) {
      errors->push_back(s);
    }
  }
  return frames;
}

Bytes ping_wire(uint8_t seq, uint32_t token = 7) {
  return wire_of(Ping{token}, seq);
}

}  // namespace

TEST(Frame, PingBytesMatchTheSpec) {
  const Ping p{0x11223344u};
  EXPECT_EQ(wire_of(p, 5), expected_wire(0x40 | 0x2A, 5, {0x44, 0x33, 0x22, 0x11}));
  // With zeros inside header and payload.
  const Mode m{0};
  EXPECT_EQ(wire_of(m, 0), expected_wire(0x40 | 0x25, 0, {0x00}));
}

TEST(Frame, OverheadIsSixBytesForEveryMessageSize) {
  EXPECT_EQ(kFrameOverheadBytes, 6u);
  EXPECT_EQ(kMaxWireFrameBytes, 126u);
  std::vector<uint8_t> payload(kMaxPayloadBytes, 0);
  Bytes out(kMaxWireFrameBytes);
  for (size_t n = 0; n <= kMaxPayloadBytes; ++n) {
    for (int fill : {0x00, 0xFF, 0x5A}) {
      std::memset(payload.data(), fill, n);
      size_t wire = 0;
      ASSERT_EQ(encode_raw_frame(MsgType::GridStrip, 0xFF, payload.data(), n, out.data(),
                                 out.size(), &wire),
                Status::Ok);
      EXPECT_EQ(wire, n + kFrameOverheadBytes);
      for (size_t i = 0; i + 1 < wire; ++i) ASSERT_NE(out[i], 0) << "no zero before the delimiter";
      EXPECT_EQ(out[wire - 1], 0);
    }
  }
}

TEST(Frame, EncodeChecksCapacityAndLength) {
  std::vector<uint8_t> payload(kMaxPayloadBytes + 1, 1);
  Bytes out(200);
  size_t n = 1;
  EXPECT_EQ(encode_raw_frame(MsgType::Ping, 0, payload.data(), kMaxPayloadBytes + 1, out.data(),
                             out.size(), &n),
            Status::BadLength);
  EXPECT_EQ(n, 0u);
  // Ping is 4 bytes: needs 10 on the wire.
  EXPECT_EQ(encode_frame(Ping{1}, 0, out.data(), 9, &n), Status::Full);
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(encode_frame(Ping{1}, 0, out.data(), 10, &n), Status::Ok);
  EXPECT_EQ(n, 10u);
  for (size_t cap = 0; cap < 4; ++cap)
    EXPECT_EQ(encode_frame(Ping{1}, 0, out.data(), cap, &n), Status::Full);
}

TEST(Frame, EncodingIntoAWrappingRingGivesTheSameBytes) {
  // A StatusLog with zeros in its payload (COBS code bytes land on both sides of the wrap), built
  // in place at every start position of a 64-byte ring (the Uno's UART tx ring).
  StatusLog m{};
  m.time_ms = 0x01000200u;
  m.event_id = 0x0300;
  m.value = 0;
  const Bytes linear = wire_of(m, 9);
  for (size_t start = 0; start < 64; ++start) {
    uint8_t ring[64];
    memset(ring, 0xAA, sizeof(ring));
    size_t n = 0;
    ASSERT_EQ(encode_frame(m, 9, ByteSpan{ring, 63, start}, linear.size(), &n), Status::Ok);
    ASSERT_EQ(n, linear.size());
    for (size_t i = 0; i < n; ++i)
      ASSERT_EQ(ring[(start + i) & 63], linear[i]) << start << " " << i;
    for (size_t i = n; i < 64; ++i) ASSERT_EQ(ring[(start + i) & 63], 0xAA) << "outside the frame";
    // One byte short of the frame: Full, as for a plain buffer.
    EXPECT_EQ(encode_frame(m, 9, ByteSpan{ring, 63, start}, linear.size() - 1, &n), Status::Full);
    EXPECT_EQ(n, 0u);
  }
}

TEST(Frame, EncoderCountsSequence) {
  FrameEncoder enc;
  Bytes out(kMaxWireFrameBytes);
  size_t n = 0;
  for (int i = 0; i < 300; ++i) {
    EXPECT_EQ(enc.next_seq(), static_cast<uint8_t>(i));
    ASSERT_EQ(enc.encode(Ping{0}, out.data(), out.size(), &n), Status::Ok);
  }
  EXPECT_EQ(enc.encode(Ping{0}, out.data(), 3, &n), Status::Full);
  EXPECT_EQ(enc.next_seq(), static_cast<uint8_t>(300)) << "failed encode does not advance";
  enc.reset();
  EXPECT_EQ(enc.next_seq(), 0);
}

TEST(FrameDecoder, DeliversTypeSeqPayload) {
  FrameDecoder<> dec;
  std::vector<Bytes> payloads;
  const auto frames = feed(dec, ping_wire(9, 0xA1B2C3D4u), &payloads);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].type, MsgType::Ping);
  EXPECT_EQ(frames[0].seq, 9);
  EXPECT_EQ(payloads[0], (Bytes{0xD4, 0xC3, 0xB2, 0xA1}));
  Ping p{};
  EXPECT_EQ(decode_message(frames[0], &p), Status::Ok);
  EXPECT_EQ(p.token, 0xA1B2C3D4u);
  Pong wrong{};
  EXPECT_EQ(decode_message(frames[0], &wrong), Status::BadType);
  EXPECT_EQ(dec.counters().frames_ok, 1);
}

TEST(FrameDecoder, SequenceGapsDuplicatesWrapAndHandshake) {
  FrameDecoder<> dec;
  Bytes wire;
  auto add = [&](const Bytes& b) { wire.insert(wire.end(), b.begin(), b.end()); };
  add(ping_wire(254));
  add(ping_wire(255));
  add(ping_wire(0));  // wrap: no gap
  add(ping_wire(3));  // gap of 2
  add(ping_wire(3));  // duplicate: dropped
  add(ping_wire(4));
  Hello h{};
  add(wire_of(h, 0));  // firmware reset: no gap although 4 -> 0
  add(ping_wire(1));
  add(ping_wire(1));  // duplicate again
  const auto frames = feed(dec, wire);
  ASSERT_EQ(frames.size(), 7u);
  const auto& c = dec.counters();
  EXPECT_EQ(c.frames_ok, 7);
  EXPECT_EQ(c.seq_gaps, 1);
  EXPECT_EQ(c.frames_lost, 2);
  EXPECT_EQ(c.duplicates, 2);
  EXPECT_EQ(c.resyncs, 0);
  // reset_sequence(): the next frame never counts as a gap.
  dec.reset_sequence();
  feed(dec, ping_wire(100));
  EXPECT_EQ(dec.counters().seq_gaps, 1);
  dec.clear_counters();
  EXPECT_EQ(dec.counters().frames_ok, 0);
}

TEST(FrameDecoder, RejectsAndCountsEachErrorKindThenRecovers) {
  FrameDecoder<> dec;
  std::vector<Status> errors;
  Bytes bad_crc = ping_wire(1);
  bad_crc[3] ^= 0x01;  // a payload byte
  Bytes bad_version = expected_wire(0x80 | 0x2A, 2, {1, 2, 3, 4});
  Bytes bad_type = expected_wire(0x40 | 0x1F, 3, {1, 2, 3, 4});
  const Bytes too_short = {0x02, 0x41, 0x01, 0x00};  // raw frame 41 00: shorter than header + CRC
  Bytes oversize;  // 130 non-zero bytes: longer than the 128-byte buffer
  oversize.push_back(0xFF);
  oversize.insert(oversize.end(), 130, 0x33);
  oversize.push_back(0);
  Bytes truncated = {0x09, 0x41, 0x02, 0x00};  // code promises 8 bytes
  Bytes wire;
  for (const Bytes* b : std::initializer_list<const Bytes*>{&bad_crc, &bad_version, &bad_type,
                                                            &too_short, &oversize, &truncated}) {
    wire.insert(wire.end(), b->begin(), b->end());
  }
  const Bytes good = ping_wire(5);
  wire.insert(wire.end(), good.begin(), good.end());
  const auto frames = feed(dec, wire, nullptr, &errors);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].seq, 5);
  EXPECT_EQ(errors, (std::vector<Status>{Status::BadCrc, Status::Mismatch, Status::BadType,
                                         Status::BadLength, Status::Full, Status::BadLength}));
  const auto& c = dec.counters();
  EXPECT_EQ(c.crc_errors, 1);
  EXPECT_EQ(c.version_errors, 1);
  EXPECT_EQ(c.type_errors, 1);
  EXPECT_EQ(c.framing_errors, 2);
  EXPECT_EQ(c.oversize_frames, 1);
  EXPECT_EQ(c.resyncs, 6);
}

TEST(FrameDecoder, CountersSaturate) {
  FrameDecoder<kDefaultDecoderBytes, uint8_t> dec;
  for (int i = 0; i < 300; ++i) {
    Frame f;
    dec.push(0x05, &f);  // truncated frames
    dec.push(0x00, &f);
  }
  EXPECT_EQ(dec.counters().framing_errors, 255);
  // frames_lost saturates too: gaps of 127 frames.
  for (int i = 0; i < 4; ++i) feed(dec, ping_wire(static_cast<uint8_t>(i * 128)));
  EXPECT_EQ(dec.counters().frames_lost, 255);
}

TEST(FrameDecoder, SmallCapacityRejectsLargeFrames) {
  FrameDecoder<16> dec;  // a tight AVR receiver
  std::vector<Status> errors;
  Telemetry t{};
  t.x_mm = 1234;
  Bytes wire = wire_of(t, 0);                            // 33-byte payload: too big
  const Bytes ok = wire_of(Velocity{100, -50, 250}, 1);  // 6-byte payload: 10 raw bytes fit
  wire.insert(wire.end(), ok.begin(), ok.end());
  const auto frames = feed(dec, wire, nullptr, &errors);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].type, MsgType::Velocity);
  EXPECT_EQ(errors, std::vector<Status>{Status::Full});
}

TEST(FrameDecoder, FitsTheAvrBudget) {
  // The default decoder's RAM on a 16-bit-size_t target is ~128 + 30 bytes; on the host size_t is
  // wider, so only bound it loosely here (the AVR figure is in shared/README.md).
  EXPECT_LE(sizeof(FrameDecoder<>), 128u + 64u);
}

TEST(FrameDecoder, ExtraDelimiterAfterResetSavesTheHello) {
  const Bytes hello = wire_of(Hello{}, 0);
  const Bytes cut(hello.begin(), hello.begin() + 20);  // a frame cut off by a reset
  for (bool extra : {false, true}) {
    FrameDecoder<> dec;
    Bytes wire = cut;
    if (extra) wire.push_back(kFrameDelimiter);
    wire.insert(wire.end(), hello.begin(), hello.end());
    const auto frames = feed(dec, wire);
    EXPECT_EQ(frames.size(), extra ? 1u : 0u) << "extra delimiter " << extra;
  }
}
