/// @file
/// Constants kept in program memory. On the AVR, flash is a separate address space (read with
/// LPM), and a const object outside it is copied into SRAM by the C start-up code, so tables and
/// strings that code only reads are placed in flash with HM_FLASH and read through the helpers
/// below. Elsewhere (host, Cortex-M) HM_FLASH is empty and the helpers are plain memory reads, so
/// the same bytes reach the same code on every target.
///
/// A pointer to an HM_FLASH object must never be dereferenced directly: on the AVR it would read
/// SRAM at the same address.
#pragma once
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#if defined(__AVR__)
#include <avr/pgmspace.h>
/// Places a namespace-scope constant in flash.
#define HM_FLASH __attribute__((__progmem__))
/// A string literal in flash (function scope only).
#define HM_FLASH_STR(s) PSTR(s)
#else
#define HM_FLASH
#define HM_FLASH_STR(s) (s)
#endif

namespace hm {

/// Copies @p bytes bytes from the HM_FLASH object at @p src_flash to SRAM at @p dst.
inline void flash_copy(void* dst, const void* src_flash, size_t bytes) {
#if defined(__AVR__)
  memcpy_P(dst, src_flash, bytes);
#else
  memcpy(dst, src_flash, bytes);
#endif
}

/// The value of the HM_FLASH object @p src_flash (a trivially copyable type).
template <typename T>
T flash_read(const T& src_flash) {
  T v;
  flash_copy(&v, &src_flash, sizeof(T));
  return v;
}

/// strncpy() from the HM_FLASH string @p src_flash: at most @p cap_bytes bytes into @p dst,
/// zero-padded, not terminated when the string fills @p cap_bytes.
inline void flash_strncpy(char* dst, const char* src_flash, size_t cap_bytes) {
#if defined(__AVR__)
  strncpy_P(dst, src_flash, cap_bytes);
#else
  strncpy(dst, src_flash, cap_bytes);
#endif
}

}  // namespace hm
