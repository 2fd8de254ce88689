/// @file
/// Writer's field appenders (out of line: see wire.hpp).
#include "hm/proto/wire.hpp"

namespace hm {
namespace proto {

__attribute__((noinline)) void Writer::put_u8(uint8_t v) {
  if (size_ < cap_) {
    out_[size_++] = v;
  } else {
    ok_ = false;
  }
}

void Writer::put_u16(uint16_t v) {
  put_u8(static_cast<uint8_t>(v & 0xFFu));
  put_u8(static_cast<uint8_t>(v >> 8));
}

void Writer::put_u32(uint32_t v) {
  put_u16(static_cast<uint16_t>(v & 0xFFFFu));
  put_u16(static_cast<uint16_t>(v >> 16));
}

}  // namespace proto
}  // namespace hm
