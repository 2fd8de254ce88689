/// @file
/// Bounds-checked little-endian field writer and reader over a caller's byte buffer. No struct
/// memcpy: every field is written byte by byte, so the wire format is the same on AVR, x86 and ARM
/// whatever their endianness, padding or int width.
///
/// Errors are sticky: once a write or read would pass the end, ok() stays false, further writes
/// are dropped and further reads return 0. Check ok() once at the end.
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace hm {
namespace proto {

/// A run of bytes in a buffer that may wrap: byte i of the run is buf[(start + i) & mask]. A
/// plain buffer is {buf, kNoWrap, 0}; a power-of-two ring of N bytes has mask N - 1. Lets a frame
/// be assembled straight in a UART's transmit ring.
struct ByteSpan {
  uint8_t* buf;
  size_t mask;   ///< ring size - 1 (a power of two minus one), or kNoWrap
  size_t start;  ///< index of byte 0 (< ring size)
  /// Byte @p i of the run.
  __attribute__((always_inline)) uint8_t& operator[](size_t i) const {
    return buf[(start + i) & mask];
  }
};
/// ByteSpan::mask of a buffer that does not wrap.
constexpr size_t kNoWrap = ~static_cast<size_t>(0);

/// Appends little-endian fields to a fixed buffer.
class Writer {
 public:
  /// Writes into @p buf, at most @p cap_bytes bytes (buf may be nullptr when cap_bytes == 0).
  Writer(uint8_t* buf, size_t cap_bytes)
      : out_{buf, kNoWrap, 0}, cap_(cap_bytes), size_(0), ok_(true) {}
  /// Writes into the run @p out (which may wrap), at most @p cap_bytes bytes.
  Writer(ByteSpan out, size_t cap_bytes) : out_(out), cap_(cap_bytes), size_(0), ok_(true) {}

  /// Appends one byte; sets the error flag instead when the buffer is full. (The put functions are
  /// out of line, in wire.cpp: inlined at every field of every message they cost the AVR's flash
  /// more than the calls.)
  void put_u8(uint8_t v);
  /// Appends @p v little-endian (2 bytes).
  void put_u16(uint16_t v);
  /// Appends @p v little-endian (4 bytes).
  void put_u32(uint32_t v);
  /// Appends @p v as its two's complement byte.
  void put_i8(int8_t v) { put_u8(static_cast<uint8_t>(v)); }
  /// Appends @p v two's complement, little-endian (2 bytes).
  void put_i16(int16_t v) { put_u16(static_cast<uint16_t>(v)); }
  /// Appends @p v two's complement, little-endian (4 bytes).
  void put_i32(int32_t v) { put_u32(static_cast<uint32_t>(v)); }
  /// Appends @p n raw bytes from @p src.
  void put_bytes(const uint8_t* src, size_t n) {
    for (size_t i = 0; i < n; ++i) put_u8(src[i]);
  }

  /// False once any write did not fit.
  bool ok() const { return ok_; }
  /// Bytes written so far.
  size_t size() const { return size_; }

 private:
  ByteSpan out_;
  size_t cap_;
  size_t size_;
  bool ok_;
};

/// Reads little-endian fields from a fixed buffer.
class Reader {
 public:
  /// Reads from @p buf, @p len bytes (buf may be nullptr when len == 0).
  Reader(const uint8_t* buf, size_t len) : buf_(buf), len_(len), pos_(0), ok_(true) {}

  /// Next byte, or 0 with the error flag set when none is left.
  uint8_t get_u8() {
    if (pos_ < len_) return buf_[pos_++];
    ok_ = false;
    return 0;
  }
  /// Next 2 bytes as a little-endian value (0 and error flag when short).
  uint16_t get_u16() {
    const uint16_t lo = get_u8();
    const uint16_t hi = get_u8();
    return static_cast<uint16_t>(lo | static_cast<uint16_t>(hi << 8));
  }
  /// Next 4 bytes as a little-endian value (0 and error flag when short).
  uint32_t get_u32() {
    const uint32_t lo = get_u16();
    const uint32_t hi = get_u16();
    return lo | (hi << 16);
  }
  /// Next byte as two's complement.
  int8_t get_i8() { return to_i8(get_u8()); }
  /// Next 2 bytes as two's complement little-endian.
  int16_t get_i16() { return to_i16(get_u16()); }
  /// Next 4 bytes as two's complement little-endian.
  int32_t get_i32() { return to_i32(get_u32()); }
  /// Copies the next @p n bytes to @p dst (zeros past the end, with the error flag set).
  void get_bytes(uint8_t* dst, size_t n) {
    for (size_t i = 0; i < n; ++i) dst[i] = get_u8();
  }

  /// False once any read passed the end.
  bool ok() const { return ok_; }
  /// Bytes not read yet.
  size_t remaining() const { return len_ - pos_; }

 private:
  // Two's complement without implementation-defined unsigned-to-signed conversions.
  static int8_t to_i8(uint8_t v) {
    return v < 0x80u ? static_cast<int8_t>(v) : static_cast<int8_t>(static_cast<int16_t>(v) - 256);
  }
  static int16_t to_i16(uint16_t v) {
    return v < 0x8000u ? static_cast<int16_t>(v)
                       : static_cast<int16_t>(static_cast<int32_t>(v) - 65536L);
  }
  static int32_t to_i32(uint32_t v) {
    return v < 0x80000000ul ? static_cast<int32_t>(v)
                            : static_cast<int32_t>(-static_cast<int32_t>(~v)) - 1;
  }

  const uint8_t* buf_;
  size_t len_;
  size_t pos_;
  bool ok_;
};

}  // namespace proto
}  // namespace hm
