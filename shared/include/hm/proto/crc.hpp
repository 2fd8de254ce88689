/// @file
/// CRC-16/CCITT-FALSE (a.k.a. CRC-16/IBM-3740): width 16, polynomial 0x1021, init 0xFFFF, no
/// reflection, no final XOR; check value over "123456789" = 0x29B1. Table-free (no flash table,
/// no RAM), about 20 AVR instructions per byte.
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace hm {
namespace proto {

/// Initial register value of CRC-16/CCITT-FALSE.
constexpr uint16_t kCrc16Init = 0xFFFFu;

/// Feeds one @p byte into the running CRC @p crc (start with kCrc16Init); returns the new CRC.
uint16_t crc16_update(uint16_t crc, uint8_t byte);

/// CRC-16/CCITT-FALSE of @p len bytes at @p data (nullptr allowed when len == 0), continuing from
/// @p crc (kCrc16Init for a fresh CRC). Never fails.
uint16_t crc16(const uint8_t* data, size_t len, uint16_t crc = kCrc16Init);

}  // namespace proto
}  // namespace hm
