// Helpers for the link tests: a scripted firmware that encodes frames, and a parser of the bytes
// the bridge sends back.
#pragma once
#include <cstdint>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "hm/proto/frame.hpp"

namespace hm::link::testing {

/// A received frame with its payload copied out of the decoder.
struct RxFrame {
  proto::MsgType type;
  uint8_t seq;
  std::vector<uint8_t> payload;
  template <typename M>
  M as() const {
    M m{};
    proto::Frame f{type, seq, static_cast<uint8_t>(payload.size()), payload.data()};
    EXPECT_EQ(proto::decode_message(f, &m), Status::Ok);
    return m;
  }
};

/// Decodes every complete frame in bytes (a fresh decoder per call).
inline std::vector<RxFrame> parse_frames(const std::vector<uint8_t>& bytes) {
  std::vector<RxFrame> out;
  proto::FrameDecoder<256> dec;
  for (uint8_t b : bytes) {
    proto::Frame f;
    if (dec.push(b, &f) == Status::Ok) {
      out.push_back(
          RxFrame{f.type, f.seq, std::vector<uint8_t>(f.payload, f.payload + f.payload_bytes)});
    }
  }
  return out;
}

/// Frames of one type.
inline std::vector<RxFrame> of_type(const std::vector<RxFrame>& frames, proto::MsgType t) {
  std::vector<RxFrame> out;
  for (const RxFrame& f : frames) {
    if (f.type == t) out.push_back(f);
  }
  return out;
}

/// Encodes firmware messages with a running sequence number.
class FakeFirmware {
 public:
  template <typename M>
  std::vector<uint8_t> frame(const M& m) {
    uint8_t buf[proto::kMaxWireFrameBytes];
    size_t n = 0;
    EXPECT_EQ(enc_.encode(m, buf, sizeof(buf), &n), Status::Ok);
    return std::vector<uint8_t>(buf, buf + n);
  }
  void reset() { enc_.reset(); }

  static proto::Hello hello(uint16_t version = proto::kProtocolVersion,
                            uint32_t hash = proto::kSchemaHash) {
    proto::Hello h{};
    h.protocol_version = version;
    h.schema_hash = hash;
    h.mcu_id = 1;
    std::strncpy(h.board_name, "testboard", sizeof(h.board_name));
    h.grid_w_cells = 96;
    h.grid_h_cells = 96;
    h.cell_mm = 50;
    h.count_max = 14;
    h.sonar_count = 8;
    return h;
  }
  /// The Mega's geometry: a ring of count sonars 90 mm from the centre, sensor i at i * 360 /
  /// count.
  static proto::SonarMounts ring(uint8_t count = 8) {
    return proto::SonarMounts{count, 0, 0, 90, 0, static_cast<uint16_t>(65536u / count)};
  }
  static proto::Telemetry telemetry(uint32_t time_ms, int32_t x_mm, int32_t y_mm,
                                    uint16_t heading_bam) {
    proto::Telemetry t{};
    t.time_ms = time_ms;
    t.x_mm = x_mm;
    t.y_mm = y_mm;
    t.heading_bam = heading_bam;
    t.mode = 3;
    return t;
  }

 private:
  proto::FrameEncoder enc_;
};

}  // namespace hm::link::testing
