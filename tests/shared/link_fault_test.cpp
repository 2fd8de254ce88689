// Fault injection over many thousands of frames (seeded): bit flips, byte replacement, drops,
// duplication, inserted garbage, truncation, bursts and whole-frame repeats. Required: no accepted
// frame that was not sent (beyond the CRC-16 collision rate, measured separately), no buffer
// overrun (run under HM_SANITIZE=ON too), and every intact frame after an intact frame delivered.
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <random>
#include <set>
#include <vector>

#include "hm/proto/codec.hpp"
#include "hm/proto/frame.hpp"
#include "proto_test_support.hpp"

using namespace hm::proto;
using hm::Status;
using hm_test::Bytes;

namespace {

struct Sent {
  Bytes key;  // type, seq, payload: what a receiver must see
  Bytes wire;
  bool touched = false;
};

const std::vector<hm_test::MsgSchema>& schema() {
  static const auto s = hm_test::SchemaParser(kSchemaText).parse();
  return s;
}

// Random valid frames of every type, with a running sequence number.
std::vector<Sent> make_frames(std::mt19937& rng, size_t n) {
  std::vector<Sent> out;
  uint8_t seq = 0;
  for (size_t i = 0; i < n; ++i) {
    const auto& m = schema()[rng() % schema().size()];
    const auto g = hm_test::generate(m, rng, false);
    Sent s;
    s.key = {static_cast<uint8_t>(m.type), seq};
    s.key.insert(s.key.end(), g.bytes.begin(), g.bytes.end());
    s.wire.resize(kMaxWireFrameBytes);
    size_t w = 0;
    EXPECT_EQ(encode_raw_frame(static_cast<MsgType>(m.type), seq, g.bytes.data(), g.bytes.size(),
                               s.wire.data(), s.wire.size(), &w),
              Status::Ok);
    s.wire.resize(w);
    out.push_back(s);
    seq = static_cast<uint8_t>(seq + 1);
  }
  return out;
}

// Checks a payload the frame layer accepted against the message decoder of its type.
Status decode_any(const Frame& f) {
  switch (f.type) {
// clang-format off
#define HM_CASE(M)                \
  case MsgType::M: {              \
    M m;                          \
    return decode_message(f, &m); \
  }
    HM_CASE(Hello)
    HM_CASE(Telemetry)
    HM_CASE(SonarScan)
    HM_CASE(GridDelta)
    HM_CASE(GridStrip)
    HM_CASE(StatusLog)
    HM_CASE(Ack)
    HM_CASE(Pong)
    HM_CASE(SonarMounts)
    HM_CASE(SelfTestReport)
    HM_CASE(HelloRequest)
    HM_CASE(Goal)
    HM_CASE(Waypoints)
    HM_CASE(Velocity)
    HM_CASE(Mode)
    HM_CASE(PoseCorrection)
    HM_CASE(MapSnapshotRequest)
    HM_CASE(StripAck)
    HM_CASE(StripRestore)
    HM_CASE(Ping)
#undef HM_CASE
    // clang-format on
  }
  return Status::BadType;
}

struct Outcome {
  size_t delivered = 0;
  size_t undetected_frame = 0;    // accepted by the frame layer but never sent
  size_t undetected_message = 0;  // ... and also accepted by the message decoder
  size_t must_deliver = 0;
  size_t must_deliver_missed = 0;
  size_t touched = 0;
};

Outcome run(std::vector<Sent>& frames, const Bytes& stream) {
  std::set<Bytes> sent_keys;
  for (const auto& s : frames) sent_keys.insert(s.key);
  std::vector<bool> got(frames.size(), false);
  FrameDecoder<> dec;
  Outcome o;
  size_t ptr = 0;
  for (uint8_t b : stream) {
    Frame f;
    if (dec.push(b, &f) != Status::Ok) continue;
    ++o.delivered;
    EXPECT_LE(f.payload_bytes, kMaxPayloadBytes);
    Bytes key = {static_cast<uint8_t>(f.type), f.seq};
    key.insert(key.end(), f.payload, f.payload + f.payload_bytes);
    if (!sent_keys.count(key)) {
      ++o.undetected_frame;
      if (decode_any(f) == Status::Ok) ++o.undetected_message;
      continue;
    }
    // The sequence number makes a key unique within 256 frames: look that far ahead (a run of
    // more lost frames than that would leave the rest unmatched, counted as missed).
    for (size_t j = ptr; j < frames.size() && j < ptr + 256; ++j) {
      if (frames[j].key == key) {
        got[j] = true;
        ptr = j + 1;
        break;
      }
    }
  }
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].touched) ++o.touched;
    if (i > 0 && !frames[i].touched && !frames[i - 1].touched) {
      ++o.must_deliver;
      if (!got[i]) ++o.must_deliver_missed;
    }
  }
  return o;
}

}  // namespace

TEST(LinkFaults, PerFrameFaultMix) {
  std::mt19937 rng(424242);
  auto frames = make_frames(rng, 40000);
  Bytes stream;
  for (auto& s : frames) {
    Bytes w = s.wire;
    if (rng() % 100 < 40) {  // 40 % of frames get one fault
      s.touched = true;
      const size_t pos = rng() % w.size();
      switch (rng() % 8) {
        case 0: {  // 1..3 bit flips
          const int flips = 1 + static_cast<int>(rng() % 3);
          for (int k = 0; k < flips; ++k)
            w[rng() % w.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
          break;
        }
        case 1:
          w[pos] = static_cast<uint8_t>(rng());
          break;
        case 2:
          w.erase(w.begin() + static_cast<long>(pos));
          break;
        case 3:
          w.insert(w.begin() + static_cast<long>(pos), w[pos]);
          break;
        case 4: {  // garbage before the frame (may contain zeros)
          Bytes g(1 + rng() % 40);
          for (auto& x : g) x = static_cast<uint8_t>(rng());
          w.insert(w.begin(), g.begin(), g.end());
          break;
        }
        case 5:
          w.resize(pos);
          break;   // truncated (sender reset mid-frame)
        case 6: {  // burst of up to 8 random bytes
          for (size_t k = pos; k < w.size() && k < pos + 1 + rng() % 8; ++k)
            w[k] = static_cast<uint8_t>(rng());
          break;
        }
        default: {  // whole frame sent twice (the copy must be dropped as a duplicate)
          const Bytes copy = w;
          w.insert(w.end(), copy.begin(), copy.end());
          s.touched = false;  // both copies are intact
          break;
        }
      }
    }
    stream.insert(stream.end(), w.begin(), w.end());
  }
  const Outcome o = run(frames, stream);
  std::printf(
      "per-frame faults: %zu frames, %zu touched, %zu delivered, %zu undetected (frame), "
      "%zu undetected (message), %zu/%zu must-deliver missed\n",
      frames.size(), o.touched, o.delivered, o.undetected_frame, o.undetected_message,
      o.must_deliver_missed, o.must_deliver);
  EXPECT_GT(o.touched, 10000u);
  // Expected undetected: ~touched * 2^-16 * (18 of 256 header values) ~ 0.01; allow 1.
  EXPECT_LE(o.undetected_frame, 1u);
  EXPECT_EQ(o.undetected_message, 0u);
  EXPECT_EQ(o.must_deliver_missed, 0u);
  EXPECT_GT(o.must_deliver, 10000u);
}

class ByteChannel : public ::testing::TestWithParam<double> {};

TEST_P(ByteChannel, RandomByteErrors) {
  const double p = GetParam();  // per byte, for each of drop / flip / duplicate / insert
  std::mt19937 rng(static_cast<unsigned>(p * 1e6) + 17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto frames = make_frames(rng, 20000);
  Bytes stream;
  for (auto& s : frames) {
    for (uint8_t b : s.wire) {
      if (u(rng) < p) {
        s.touched = true;
        continue;  // dropped
      }
      if (u(rng) < p) {
        s.touched = true;
        b ^= static_cast<uint8_t>(1u << (rng() % 8));
      }
      stream.push_back(b);
      if (u(rng) < p) {
        s.touched = true;
        stream.push_back(b);
      }
      if (u(rng) < p) {
        s.touched = true;
        stream.push_back(static_cast<uint8_t>(rng()));
      }
    }
  }
  const Outcome o = run(frames, stream);
  std::printf(
      "byte error rate %.0e: %zu frames, %zu touched, %zu delivered, %zu undetected, "
      "%zu/%zu must-deliver missed\n",
      p, frames.size(), o.touched, o.delivered, o.undetected_frame, o.must_deliver_missed,
      o.must_deliver);
  EXPECT_LE(o.undetected_frame, 1u);
  EXPECT_EQ(o.undetected_message, 0u);
  EXPECT_EQ(o.must_deliver_missed, 0u);
}

INSTANTIATE_TEST_SUITE_P(Rates, ByteChannel, ::testing::Values(1e-4, 1e-3, 1e-2));

// The residual error rate the CRC allows: random raw frames (what a receiver sees from garbage
// between two delimiters) pass the CRC with probability 2^-16. The header check (2 version bits
// and 18 of 64 types) then keeps about 7 % of those, and the message length checks fewer still.
TEST(LinkFaults, CrcCollisionRateOfRandomGarbage) {
  std::mt19937 rng(99);
  const size_t n = size_t(1) << 21;
  size_t crc_pass = 0, header_pass = 0, message_pass = 0;
  uint8_t raw[kMaxRawFrameBytes];
  for (size_t i = 0; i < n; ++i) {
    const size_t len = 4 + rng() % 17;
    for (size_t k = 0; k < len; ++k) raw[k] = static_cast<uint8_t>(rng());
    Frame f;
    const Status s = parse_frame(raw, len, &f);
    if (s != Status::BadCrc) ++crc_pass;
    if (s == Status::Ok) {
      ++header_pass;
      if (decode_any(f) == Status::Ok) ++message_pass;
    }
  }
  const double expected = static_cast<double>(n) / 65536.0;  // 32
  std::printf(
      "random garbage: %zu frames, CRC passed %zu (expected %.1f = n/65536), header passed "
      "%zu, message decoders passed %zu\n",
      n, crc_pass, expected, header_pass, message_pass);
  // Poisson(32): 4 sigma ~ 23.
  EXPECT_GE(static_cast<double>(crc_pass), expected - 23);
  EXPECT_LE(static_cast<double>(crc_pass), expected + 23);
  EXPECT_LE(header_pass, crc_pass / 4 + 3);
  EXPECT_LE(message_pass, header_pass);
}
