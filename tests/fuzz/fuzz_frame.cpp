// libFuzzer target for the wire protocol (issue 8): the stream decoder and every message decoder.
//
// Properties checked on every input (a failure traps, so libFuzzer reports it):
//  1. The input as a byte stream through FrameDecoder: no crash / overrun (ASan, UBSan); every
//     delivered frame has payload_bytes <= kMaxPayloadBytes and a known type; its payload decodes
//     or is rejected with a Status, never anything else.
//  2. The input as a raw payload of every message type: decode_payload either rejects it or
//     accepts it, and an accepted payload re-encodes to exactly the input (the encoding is
//     canonical, so a decoder cannot silently drop or invent bytes).
//  3. Up to kMaxPayloadBytes of the input framed with encode_raw_frame comes back unchanged
//     through a fresh FrameDecoder.
//
// Build and run: tests/fuzz/tests.cmake (CTest `fuzz_frame`), or by hand:
//   clang++ -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -Ishared/include \
//     tests/fuzz/fuzz_frame.cpp shared/src/*.cpp -o fuzz_frame
//   ./fuzz_frame -max_total_time=20 tests/fuzz/corpus/frame
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "hm/proto/codec.hpp"
#include "hm/proto/frame.hpp"

using namespace hm::proto;
using hm::Status;

namespace {

void check(bool ok) {
  if (!ok) __builtin_trap();
}

template <typename M>
Status roundtrip_payload(const uint8_t* data, size_t size) {
  M m;
  memset(static_cast<void*>(&m), 0x5A, sizeof m);
  const Status s = decode_payload(data, size, &m);
  if (s != Status::Ok) {
    check(s == Status::BadLength || s == Status::Invalid);
    return s;
  }
  uint8_t buf[kMaxPayloadBytes];
  size_t n = 0;
  check(encode_payload(m, buf, sizeof buf, &n) == Status::Ok);
  check(n == size && memcmp(buf, data, size) == 0);
  return s;
}

Status roundtrip_any(MsgType t, const uint8_t* data, size_t size) {
  switch (t) {
// clang-format off
#define HM_CASE(M) \
  case MsgType::M: \
    return roundtrip_payload<M>(data, size);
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
  check(false);
  return Status::BadType;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // 1. stream
  FrameDecoder<kDefaultDecoderBytes, uint32_t> dec;
  for (size_t i = 0; i < size; ++i) {
    Frame f;
    const Status s = dec.push(data[i], &f);
    if (s != Status::Ok) continue;
    check(f.payload_bytes <= kMaxPayloadBytes && is_known_msg_type(static_cast<uint8_t>(f.type)));
    // The payload must be copied: the next push may overwrite the decoder's buffer.
    uint8_t copy[kMaxPayloadBytes];
    memcpy(copy, f.payload, f.payload_bytes);
    roundtrip_any(f.type, copy, f.payload_bytes);
  }
  // 2. every message decoder on the raw input
  for (MsgType t : kAllMsgTypes) roundtrip_any(t, data, size);
  // 3. framing round trip
  const size_t n = size < kMaxPayloadBytes ? size : kMaxPayloadBytes;
  uint8_t wire[kMaxWireFrameBytes];
  size_t wire_bytes = 0;
  const MsgType t = kAllMsgTypes[size % kMsgTypeCount];
  const uint8_t seq = size > 0 ? data[0] : 0;
  check(encode_raw_frame(t, seq, data, n, wire, sizeof wire, &wire_bytes) == Status::Ok);
  check(wire_bytes == n + kFrameOverheadBytes);
  FrameDecoder<> rx;
  int frames = 0;
  for (size_t i = 0; i < wire_bytes; ++i) {
    Frame f;
    const Status s = rx.push(wire[i], &f);
    if (i + 1 < wire_bytes) {
      check(s == Status::Empty);
      continue;
    }
    check(s == Status::Ok && f.type == t && f.seq == seq && f.payload_bytes == n &&
          memcmp(f.payload, data, n) == 0);
    ++frames;
  }
  check(frames == 1);
  return 0;
}
