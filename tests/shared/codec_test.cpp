// Table-driven round trip of every message: random payloads generated from kSchemaText (an
// independent description of the layout) must decode into the right named fields and re-encode
// to the same bytes; truncated, extended and out-of-domain payloads are rejected.
#include <gtest/gtest.h>

#include <cstring>
#include <functional>

#include "hm/proto/codec.hpp"
#include "proto_test_support.hpp"

using namespace hm::proto;
using hm::Status;
using hm_test::Bytes;
using hm_test::Generated;

namespace {

using Values = std::map<std::string, int64_t>;

int64_t at(const Values& v, const std::string& k) {
  auto it = v.find(k);
  if (it == v.end()) {
    ADD_FAILURE() << "schema has no field " << k;
    return -1;
  }
  return it->second;
}
std::string idx(const char* name, size_t i) {
  return std::string(name) + "[" + std::to_string(i) + "]";
}

#define F(field) EXPECT_EQ(static_cast<int64_t>(m.field), at(v, #field)) << #field

void check(const Values& v, const Hello& m) {
  F(protocol_version);
  F(schema_hash);
  F(mcu_id);
  for (size_t i = 0; i < Hello::kBoardNameBytes; ++i)
    EXPECT_EQ(static_cast<uint8_t>(m.board_name[i]), at(v, idx("board_name", i)));
  F(grid_w_cells);
  F(grid_h_cells);
  F(cell_mm);
  F(count_max);
  F(sonar_count);
  F(build_id);
  F(reset_cause_flags);
  F(last_assert_id);
}
void check(const Values& v, const Telemetry& m) {
  F(time_ms);
  F(x_mm);
  F(y_mm);
  F(heading_bam);
  F(enc_left_counts);
  F(enc_right_counts);
  F(motor_left_permille);
  F(motor_right_permille);
  F(behaviour_id);
  F(mode);
  F(obstacle_flags);
  F(v_mm_s);
  F(omega_mrad_s);
}
void check(const Values& v, const SonarScan& m) {
  F(time_ms);
  F(x_mm);
  F(y_mm);
  F(heading_bam);
  F(count);
  for (size_t i = 0; i < SonarScan::kMaxReadings; ++i) {
    const SonarReading& r = m.readings[i];
    if (i < m.count) {
      EXPECT_EQ(r.sensor_index, at(v, idx("readings", i) + ".sensor_index"));
      EXPECT_EQ(r.range_mm, at(v, idx("readings", i) + ".range_mm"));
      EXPECT_EQ(r.status, at(v, idx("readings", i) + ".status"));
      EXPECT_EQ(r.dt_ms, at(v, idx("readings", i) + ".dt_ms"));
    } else {
      EXPECT_EQ(r.sensor_index + r.range_mm + r.status + r.dt_ms, 0) << "unused entries are zeroed";
    }
  }
}
void check(const Values& v, const GridDelta& m) {
  F(origin_x_cells);
  F(origin_y_cells);
  F(count);
  for (size_t i = 0; i < GridDelta::kMaxCells; ++i) {
    if (i < m.count) {
      EXPECT_EQ(m.cells[i].cell_index, at(v, idx("cells", i) + ".cell_index"));
      EXPECT_EQ(m.cells[i].value, at(v, idx("cells", i) + ".value"));
    } else {
      EXPECT_EQ(m.cells[i].cell_index + m.cells[i].value, 0);
    }
  }
}
template <typename S>
void check_strip(const Values& v, const S& m) {
  F(strip_seq);
  F(origin_x_cells);
  F(origin_y_cells);
  F(axis);
  F(length_cells);
  for (size_t i = 0; i < S::kMaxCells; ++i) {
    const int cell = (m.cells_packed[i / 2] >> (4 * (i % 2))) & 0xF;
    if (i < m.length_cells) {
      EXPECT_EQ(cell, at(v, idx("cells_packed", i))) << i;
    } else {
      EXPECT_EQ(cell, 0) << i;
    }
  }
}
void check(const Values& v, const GridStrip& m) {
  check_strip(v, m);
}
void check(const Values& v, const StripRestore& m) {
  check_strip(v, m);
}
void check(const Values& v, const StatusLog& m) {
  F(time_ms);
  F(event_id);
  F(value);
  F(free_stack_bytes);
  F(loop_overruns);
  F(worst_tick_us);
  F(rejected_readings);
  F(rx_crc_errors);
  F(rx_seq_gaps);
  F(rx_framing_errors);
  F(tx_dropped_frames);
}
void check(const Values& v, const Ack& m) {
  F(acked_type);
  F(acked_seq);
  F(result);
}
void check(const Values& v, const Pong& m) {
  F(token);
  F(time_ms);
}
void check(const Values& v, const SonarMounts& m) {
  F(count);
  F(origin_x_mm);
  F(origin_y_mm);
  F(radius_mm);
  F(first_bearing_bam);
  F(step_bam);
}
void check(const Values& v, const SelfTestReport& m) {
  F(flags);
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(m.run_counts[i / 2][i % 2], at(v, idx("run_counts", i)));
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(m.adc_min_counts[i], at(v, idx("adc_min_counts", i)));
    EXPECT_EQ(m.adc_max_counts[i], at(v, idx("adc_max_counts", i)));
  }
  F(count);
  for (size_t i = 0; i < SelfTestReport::kMaxSonars; ++i) {
    const SelfTestSonar& s = m.sonars[i];
    if (i < m.count) {
      EXPECT_EQ(s.pings, at(v, idx("sonars", i) + ".pings"));
      EXPECT_EQ(s.echoes, at(v, idx("sonars", i) + ".echoes"));
      EXPECT_EQ(s.min_mm, at(v, idx("sonars", i) + ".min_mm"));
      EXPECT_EQ(s.max_mm, at(v, idx("sonars", i) + ".max_mm"));
    } else {
      EXPECT_EQ(s.pings + s.echoes + s.min_mm + s.max_mm, 0) << "unused entries are zeroed";
    }
  }
}
void check(const Values& v, const HelloRequest& m) {
  F(protocol_version);
  F(schema_hash);
}
void check(const Values& v, const Goal& m) {
  F(x_mm);
  F(y_mm);
  F(heading_bam);
  F(flags);
}
void check(const Values& v, const Waypoints& m) {
  F(flags);
  F(count);
  for (size_t i = 0; i < Waypoints::kMaxPoints; ++i) {
    if (i < m.count) {
      EXPECT_EQ(m.points[i].x_mm, at(v, idx("points", i) + ".x_mm"));
      EXPECT_EQ(m.points[i].y_mm, at(v, idx("points", i) + ".y_mm"));
    } else {
      EXPECT_EQ(m.points[i].x_mm, 0);
      EXPECT_EQ(m.points[i].y_mm, 0);
    }
  }
}
void check(const Values& v, const Velocity& m) {
  F(v_mm_s);
  F(omega_mrad_s);
  F(timeout_ms);
}
void check(const Values& v, const Mode& m) {
  F(mode);
}
void check(const Values& v, const PoseCorrection& m) {
  F(time_ms);
  F(x_mm);
  F(y_mm);
  F(heading_bam);
}
void check(const Values& v, const MapSnapshotRequest& m) {
  F(flags);
}
void check(const Values& v, const StripAck& m) {
  F(strip_seq);
}
void check(const Values& v, const Ping& m) {
  F(token);
}
#undef F

struct Case {
  MsgType type;
  // Decodes @p g, checks every field, re-encodes; returns the decode status.
  std::function<Status(const Generated& g, Bytes* reencoded)> roundtrip;
  std::function<Status(const Bytes& b)> decode_only;
};

template <typename M>
Case make_case() {
  Case c;
  c.type = M::kType;
  c.roundtrip = [](const Generated& g, Bytes* re) {
    M m;
    std::memset(static_cast<void*>(&m), 0xA5, sizeof m);  // decoders must write every field
    const Status s = decode_payload(g.bytes.data(), g.bytes.size(), &m);
    if (s != Status::Ok) return s;
    check(g.v, m);
    re->assign(kMaxPayloadBytes + 8, 0xEE);
    size_t n = 0;
    EXPECT_EQ(encode_payload(m, re->data(), re->size(), &n), Status::Ok);
    re->resize(n);
    return s;
  };
  c.decode_only = [](const Bytes& b) {
    M m;
    return decode_payload(b.data(), b.size(), &m);
  };
  return c;
}

std::vector<Case> all_cases() {
  return {make_case<Hello>(),
          make_case<Telemetry>(),
          make_case<SonarScan>(),
          make_case<GridDelta>(),
          make_case<GridStrip>(),
          make_case<StatusLog>(),
          make_case<Ack>(),
          make_case<Pong>(),
          make_case<SonarMounts>(),
          make_case<SelfTestReport>(),
          make_case<HelloRequest>(),
          make_case<Goal>(),
          make_case<Waypoints>(),
          make_case<Velocity>(),
          make_case<Mode>(),
          make_case<PoseCorrection>(),
          make_case<MapSnapshotRequest>(),
          make_case<StripAck>(),
          make_case<StripRestore>(),
          make_case<Ping>()};
}

const hm_test::MsgSchema& schema_of(MsgType t) {
  static const std::vector<hm_test::MsgSchema> all = hm_test::SchemaParser(kSchemaText).parse();
  for (const auto& s : all)
    if (s.type == static_cast<int>(t)) return s;
  throw std::runtime_error("type not in schema");
}

}  // namespace

TEST(Codec, EveryMessageTypeHasACase) {
  const auto cases = all_cases();
  ASSERT_EQ(cases.size(), kMsgTypeCount);
  for (size_t i = 0; i < kMsgTypeCount; ++i) EXPECT_EQ(cases[i].type, kAllMsgTypes[i]);
}

TEST(Codec, RoundTripRandomPayloads) {
  std::mt19937 rng(20261212);
  for (const Case& c : all_cases()) {
    SCOPED_TRACE(msg_type_name(c.type));
    const auto& schema = schema_of(c.type);
    for (int iter = 0; iter < 300; ++iter) {
      const Generated g = hm_test::generate(schema, rng, iter == 0);
      Bytes re;
      ASSERT_EQ(c.roundtrip(g, &re), Status::Ok) << "iteration " << iter;
      ASSERT_EQ(re, g.bytes) << "re-encoding differs, iteration " << iter;
      if (iter == 0) {
        EXPECT_EQ(g.bytes.size(), max_payload_bytes(c.type));
      }
      EXPECT_LE(g.bytes.size(), kMaxPayloadBytes);
    }
  }
}

TEST(Codec, TruncatedOrExtendedPayloadIsBadLength) {
  std::mt19937 rng(7);
  for (const Case& c : all_cases()) {
    SCOPED_TRACE(msg_type_name(c.type));
    const auto& schema = schema_of(c.type);
    for (int iter = 0; iter < 50; ++iter) {
      const Generated g = hm_test::generate(schema, rng, false);
      for (size_t cut = 0; cut < g.bytes.size(); ++cut) {
        Bytes b(g.bytes.begin(), g.bytes.begin() + static_cast<long>(cut));
        EXPECT_EQ(c.decode_only(b), Status::BadLength) << "cut to " << cut;
      }
      Bytes longer = g.bytes;
      longer.push_back(static_cast<uint8_t>(rng()));
      EXPECT_EQ(c.decode_only(longer), Status::BadLength);
    }
  }
}

TEST(Codec, CountAboveCapacityIsBadLength) {
  // count byte offsets from the schema: SonarScan at 14, GridDelta at 4, Waypoints at 1.
  struct Over {
    MsgType type;
    size_t count_offset;
    size_t capacity;
    size_t elem_bytes;
  };
  const Over overs[] = {{MsgType::SonarScan, 14, SonarScan::kMaxReadings, 5},
                        {MsgType::GridDelta, 4, GridDelta::kMaxCells, 3},
                        {MsgType::Waypoints, 1, Waypoints::kMaxPoints, 8}};
  for (const auto& o : overs) {
    for (const Case& c : all_cases()) {
      if (c.type != o.type) continue;
      Bytes b(o.count_offset + 1 + (o.capacity + 1) * o.elem_bytes, 1);
      b[o.count_offset] = static_cast<uint8_t>(o.capacity + 1);
      EXPECT_EQ(c.decode_only(b), Status::BadLength) << msg_type_name(c.type);
    }
  }
  Bytes strip = {1, 0, 2, 0, 3, 0, 0, static_cast<uint8_t>(GridStrip::kMaxCells + 1)};
  strip.resize(strip.size() + (GridStrip::kMaxCells + 2) / 2, 0x11);
  GridStrip s;
  EXPECT_EQ(decode_payload(strip.data(), strip.size(), &s), Status::BadLength);
}

TEST(Codec, OutOfDomainFieldsAreInvalid) {
  Mode mode;
  const uint8_t bad_mode[] = {7};
  EXPECT_EQ(decode_payload(bad_mode, 1, &mode), Status::Invalid);
  const uint8_t good_mode[] = {6};
  EXPECT_EQ(decode_payload(good_mode, 1, &mode), Status::Ok);

  GridStrip s;
  // seq, x, y, axis=2, length 1, one packed byte
  const uint8_t bad_axis[] = {0, 0, 0, 0, 0, 0, 2, 1, 0x05};
  EXPECT_EQ(decode_payload(bad_axis, sizeof bad_axis, &s), Status::Invalid);
  const uint8_t zero_len[] = {0, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(decode_payload(zero_len, sizeof zero_len, &s), Status::Invalid);
  const uint8_t dirty_pad[] = {0, 0, 0, 0,    0,
                               0, 1, 3, 0x21, 0x53};  // 3 cells: high nibble of byte 2 must be 0
  EXPECT_EQ(decode_payload(dirty_pad, sizeof dirty_pad, &s), Status::Invalid);
  const uint8_t clean_pad[] = {0, 0, 0, 0, 0, 0, 1, 3, 0x21, 0x03};
  ASSERT_EQ(decode_payload(clean_pad, sizeof clean_pad, &s), Status::Ok);
  EXPECT_EQ(s.axis, 1);
  EXPECT_EQ(s.cells_packed[0], 0x21);
  EXPECT_EQ(s.cells_packed[1], 0x03);
}

TEST(Codec, LittleEndianByHand) {
  Telemetry t{};
  t.time_ms = 0x04030201u;
  t.x_mm = -2;             // FE FF FF FF
  t.y_mm = 0x7F000001;     // 01 00 00 7F
  t.heading_bam = 0xBEEF;  // EF BE
  t.v_mm_s = -300;         // 0xFED4 -> D4 FE
  uint8_t buf[64];
  size_t n = 0;
  ASSERT_EQ(encode_payload(t, buf, sizeof buf, &n), Status::Ok);
  ASSERT_EQ(n, 33u);
  const uint8_t head[] = {0x01, 0x02, 0x03, 0x04, 0xFE, 0xFF, 0xFF,
                          0xFF, 0x01, 0x00, 0x00, 0x7F, 0xEF, 0xBE};
  EXPECT_EQ(0, std::memcmp(buf, head, sizeof head));
  EXPECT_EQ(buf[29], 0xD4);
  EXPECT_EQ(buf[30], 0xFE);
}

TEST(Codec, EncodeIntoSmallBufferIsFull) {
  Telemetry t{};
  uint8_t buf[40];
  size_t n = 99;
  EXPECT_EQ(encode_payload(t, buf, 32, &n), Status::Full);
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(encode_payload(t, buf, 33, &n), Status::Ok);
  EXPECT_EQ(n, 33u);
}

TEST(Codec, ExtremeSignedValues) {
  PoseCorrection p{0xFFFFFFFFu, INT32_MIN, INT32_MAX, 0xFFFF};
  uint8_t buf[32];
  size_t n = 0;
  ASSERT_EQ(encode_payload(p, buf, sizeof buf, &n), Status::Ok);
  PoseCorrection q{};
  ASSERT_EQ(decode_payload(buf, n, &q), Status::Ok);
  EXPECT_EQ(q.time_ms, 0xFFFFFFFFu);
  EXPECT_EQ(q.x_mm, INT32_MIN);
  EXPECT_EQ(q.y_mm, INT32_MAX);
  Velocity v{INT16_MIN, INT16_MAX, 0};
  ASSERT_EQ(encode_payload(v, buf, sizeof buf, &n), Status::Ok);
  Velocity w{};
  ASSERT_EQ(decode_payload(buf, n, &w), Status::Ok);
  EXPECT_EQ(w.v_mm_s, INT16_MIN);
  EXPECT_EQ(w.omega_mrad_s, INT16_MAX);
}
