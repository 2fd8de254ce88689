// CRC-16/CCITT-FALSE against its catalogued check value and a bit-by-bit reference.
#include <gtest/gtest.h>

#include <random>

#include "hm/proto/crc.hpp"
#include "proto_test_support.hpp"

using namespace hm::proto;

TEST(Crc16, CheckValue) {
  // Catalogue of parametrised CRC algorithms (Greg Cook): CRC-16/IBM-3740 check = 0x29B1.
  const uint8_t msg[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc16(msg, sizeof msg), 0x29B1);
  EXPECT_EQ(hm_test::crc16_bitwise(msg, sizeof msg), 0x29B1) << "reference itself";
}

TEST(Crc16, EmptyIsInit) {
  EXPECT_EQ(crc16(nullptr, 0), 0xFFFF);
}

TEST(Crc16, MatchesBitwiseReferenceOnAllSingleBytesAndRandomData) {
  for (int b = 0; b < 256; ++b) {
    const uint8_t v = static_cast<uint8_t>(b);
    ASSERT_EQ(crc16(&v, 1), hm_test::crc16_bitwise(&v, 1)) << b;
  }
  std::mt19937 rng(1);
  for (int iter = 0; iter < 2000; ++iter) {
    std::vector<uint8_t> d(rng() % 200);
    for (auto& x : d) x = static_cast<uint8_t>(rng());
    ASSERT_EQ(crc16(d.data(), d.size()), hm_test::crc16_bitwise(d.data(), d.size()));
    // Incremental == one shot.
    const size_t cut = d.empty() ? 0 : rng() % d.size();
    const uint16_t part = crc16(d.data(), cut);
    ASSERT_EQ(crc16(d.data() + cut, d.size() - cut, part), crc16(d.data(), d.size()));
  }
}
