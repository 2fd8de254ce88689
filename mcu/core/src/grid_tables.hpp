/// @file
/// Private to the mapping core: constant byte tables kept in flash on the AVR (where flash is a
/// separate address space read with LPM) and ordinary const data elsewhere. Tables are built by
/// constexpr functions so that host and target hold the same bytes by construction.
#pragma once
#include <stdint.h>

#if defined(__AVR__)
#include <avr/pgmspace.h>
#define HM_GRID_FLASH __attribute__((__progmem__))
#else
#define HM_GRID_FLASH
#endif

#include "hm/core/himm.hpp"

namespace hm {
namespace grid_detail {

/// A 256-entry byte table.
struct ByteTable {
  uint8_t v[256];
};

/// Byte @p i of a table in flash.
inline uint8_t flash_u8(const uint8_t* p) {
#if defined(__AVR__)
  return pgm_read_byte(p);
#else
  return *p;
#endif
}

/// Pass-through tables: byte b with its low (hi=false) or high nibble code decremented.
constexpr ByteTable make_dec_table(bool hi) {
  ByteTable t{};
  for (uint16_t b = 0; b < 256; ++b) {
    const uint8_t lo = static_cast<uint8_t>(b & 0x0Fu);
    const uint8_t hn = static_cast<uint8_t>(b >> 4);
    t.v[b] = hi ? static_cast<uint8_t>((himm_dec(hn) << 4) | lo)
                : static_cast<uint8_t>((hn << 4) | himm_dec(lo));
  }
  return t;
}

/// Magic for exact floor(u / d) = ((u * m) >> 16) >> (s - 16) over 0 <= u <= u_max.
struct DivMagic {
  uint16_t m;
  uint8_t s;
};
constexpr DivMagic find_div_magic(uint16_t d, uint32_t u_max) {
  for (uint8_t s = 16; s < 32; ++s) {
    const uint32_t two_s = uint32_t{1} << s;
    const uint32_t m = (two_s + d - 1u) / d;
    if (m > 0xFFFFu) break;
    const uint32_t e = m * d - two_s;
    if (u_max * e < two_s) return DivMagic{static_cast<uint16_t>(m), s};
  }
  return DivMagic{0, 0};
}

}  // namespace grid_detail
}  // namespace hm
