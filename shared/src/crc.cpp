/// @file
/// CRC-16/CCITT-FALSE, table-free (see the derivation at the end of the file).
#include "hm/proto/crc.hpp"

namespace hm {
namespace proto {

uint16_t crc16_update(uint16_t crc, uint8_t byte) {
  uint8_t x = static_cast<uint8_t>((crc >> 8) ^ byte);
  x = static_cast<uint8_t>(x ^ (x >> 4));
  const uint16_t x16 = x;
  return static_cast<uint16_t>(static_cast<uint16_t>(crc << 8) ^ static_cast<uint16_t>(x16 << 12) ^
                               static_cast<uint16_t>(x16 << 5) ^ x16);
}

uint16_t crc16(const uint8_t* data, size_t len, uint16_t crc) {
  for (size_t i = 0; i < len; ++i) crc = crc16_update(crc, data[i]);
  return crc;
}

}  // namespace proto
}  // namespace hm

// Derivation. For the MSB-first CRC with generator G(x) = x^16 + x^12 + x^5 + 1 (0x1021), one byte
// step is crc' = (crc << 8) ^ T[(crc >> 8) ^ byte], where T[v] is v(x)·x^16 mod G. Writing
// v = h·x^4 + l (nibbles), the x^12 term of G folds the high nibble back into the low one, so with
// x = v ^ (v >> 4) the table entry is T[v] = x ^ (x << 5) ^ (x << 12) (bits above 15 drop out).
// This is the well-known table-free byte-wise form; tests/shared/crc_test.cpp checks it against a
// bit-by-bit reference on random data and against the catalogued check value 0x29B1.
