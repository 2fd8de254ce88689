// COBS against the worked examples of the COBS paper / Wikipedia (written out by hand below), a
// reference encoder on random data, and the streaming decoder's error cases.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "hm/proto/cobs.hpp"
#include "proto_test_support.hpp"

using namespace hm::proto;
using hm::Status;
using hm_test::Bytes;

namespace {

Bytes seq_bytes(uint8_t first, size_t n) {
  Bytes b;
  for (size_t i = 0; i < n; ++i) b.push_back(static_cast<uint8_t>(first + i));
  return b;
}
Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

struct Vector {
  Bytes raw;
  Bytes encoded;  // without the 0x00 delimiter
};

// The eleven examples from the Wikipedia COBS article (derived from the paper's definition).
std::vector<Vector> vectors() {
  const Bytes r01_fe = seq_bytes(0x01, 254);                             // 01 02 .. FE
  const Bytes r00_fe = seq_bytes(0x00, 255);                             // 00 01 .. FE
  const Bytes r01_ff = seq_bytes(0x01, 255);                             // 01 .. FF
  const Bytes r02_ff_00 = cat({seq_bytes(0x02, 254), {0x00}});           // 02 .. FF 00
  const Bytes r03_ff_00_01 = cat({seq_bytes(0x03, 253), {0x00, 0x01}});  // 03 .. FF 00 01
  return {
      {{0x00}, {0x01, 0x01}},
      {{0x00, 0x00}, {0x01, 0x01, 0x01}},
      {{0x00, 0x11, 0x00}, {0x01, 0x02, 0x11, 0x01}},
      {{0x11, 0x22, 0x00, 0x33}, {0x03, 0x11, 0x22, 0x02, 0x33}},
      {{0x11, 0x22, 0x33, 0x44}, {0x05, 0x11, 0x22, 0x33, 0x44}},
      {{0x11, 0x00, 0x00, 0x00}, {0x02, 0x11, 0x01, 0x01, 0x01}},
      {r01_fe, cat({{0xFF}, r01_fe})},
      {r00_fe, cat({{0x01, 0xFF}, seq_bytes(0x01, 254)})},
      {r01_ff, cat({{0xFF}, r01_fe, {0x02, 0xFF}})},
      {r02_ff_00, cat({{0xFF}, seq_bytes(0x02, 254), {0x01, 0x01}})},
      {r03_ff_00_01, cat({{0xFE}, seq_bytes(0x03, 253), {0x02, 0x01}})},
  };
}

// Streams @p wire through a decoder with a @p cap byte buffer; returns the statuses of the
// bytes that ended frames (non-Empty) and the last decoded frame.
std::vector<Status> stream(const Bytes& wire, size_t cap, Bytes* last) {
  CobsRxState st;
  cobs_rx_reset(&st);
  Bytes buf(cap);
  std::vector<Status> out;
  for (uint8_t b : wire) {
    const Status s = cobs_rx_push(&st, buf.data(), buf.size(), b);
    if (s == Status::Empty) continue;
    out.push_back(s);
    if (s == Status::Ok && last)
      last->assign(buf.begin(), buf.begin() + static_cast<long>(st.size_bytes));
  }
  return out;
}

}  // namespace

TEST(Cobs, ReferenceEncoderMatchesPublishedExamples) {
  for (const auto& v : vectors()) EXPECT_EQ(hm_test::cobs_encode_reference(v.raw), v.encoded);
}

TEST(Cobs, InPlaceEncoderMatchesExamplesThatFit) {
  int tested = 0;
  for (const auto& v : vectors()) {
    if (v.raw.size() > kCobsInPlaceMaxBytes) continue;
    Bytes buf(1 + v.raw.size());
    std::copy(v.raw.begin(), v.raw.end(), buf.begin() + 1);
    ASSERT_EQ(cobs_encode_in_place(buf.data(), v.raw.size()), v.raw.size() + 1);
    EXPECT_EQ(buf, v.encoded);
    ++tested;
  }
  EXPECT_EQ(tested, 6);
  Bytes big(1 + kCobsInPlaceMaxBytes + 1, 0x55);
  EXPECT_EQ(cobs_encode_in_place(big.data(), kCobsInPlaceMaxBytes + 1), 0u);
}

TEST(Cobs, StreamingDecoderDecodesEveryExample) {
  for (const auto& v : vectors()) {
    Bytes wire = v.encoded;
    wire.push_back(0);
    Bytes got;
    const auto st = stream(wire, 300, &got);
    ASSERT_EQ(st.size(), 1u);
    EXPECT_EQ(st[0], Status::Ok);
    EXPECT_EQ(got, v.raw);
  }
}

TEST(Cobs, InPlaceMatchesReferenceOnRandomData) {
  std::mt19937 rng(3);
  for (int iter = 0; iter < 5000; ++iter) {
    Bytes raw(rng() % (kCobsInPlaceMaxBytes + 1));
    const auto zero_every = 1 + rng() % 40;  // vary zero density: all zeros .. 1 in 40
    for (auto& b : raw) b = (rng() % zero_every == 0) ? 0 : static_cast<uint8_t>(1 + rng() % 255);
    Bytes buf(1 + raw.size());
    std::copy(raw.begin(), raw.end(), buf.begin() + 1);
    ASSERT_EQ(cobs_encode_in_place(buf.data(), raw.size()), raw.size() + 1);
    ASSERT_EQ(buf, hm_test::cobs_encode_reference(raw));
    for (uint8_t b : buf) ASSERT_NE(b, 0);
    buf.push_back(0);
    Bytes got;
    const auto st = stream(buf, 300, &got);
    if (raw.empty()) {
      ASSERT_EQ(st.size(), 1u);  // 01 00 = an empty frame that started: Ok with 0 bytes
    }
    ASSERT_EQ(st.back(), Status::Ok);
    ASSERT_EQ(got, raw);
  }
}

TEST(Cobs, DecoderErrorsAndResync) {
  Bytes got;
  // Idle delimiters are ignored.
  EXPECT_TRUE(stream({0x00, 0x00, 0x00}, 16, &got).empty());
  // Truncated block (code says 4 data bytes, 2 arrive), then a good frame.
  auto st = stream({0x05, 0x11, 0x22, 0x00, 0x03, 0x11, 0x22, 0x00}, 16, &got);
  ASSERT_EQ(st.size(), 2u);
  EXPECT_EQ(st[0], Status::BadLength);
  EXPECT_EQ(st[1], Status::Ok);
  EXPECT_EQ(got, (Bytes{0x11, 0x22}));
  // Oversize: 6 data bytes into a 4-byte buffer, then a good frame.
  st = stream({0x07, 1, 2, 3, 4, 5, 6, 0x00, 0x02, 0x09, 0x00}, 4, &got);
  ASSERT_EQ(st.size(), 2u);
  EXPECT_EQ(st[0], Status::Full);
  EXPECT_EQ(st[1], Status::Ok);
  EXPECT_EQ(got, (Bytes{0x09}));
  // Exactly full is fine: 4 bytes (with an implicit zero) into a 4-byte buffer.
  st = stream({0x02, 0x07, 0x03, 0x08, 0x09, 0x00}, 4, &got);
  ASSERT_EQ(st.size(), 1u);
  EXPECT_EQ(st[0], Status::Ok);
  EXPECT_EQ(got, (Bytes{0x07, 0x00, 0x08, 0x09}));
}
