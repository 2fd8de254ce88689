/// @file
/// COBS: in-place encoder for small blocks and a byte-at-a-time decoder.
#include "hm/proto/cobs.hpp"

namespace hm {
namespace proto {

size_t cobs_encode_in_place(uint8_t* buf, size_t raw_bytes) {
  return cobs_encode_in_place(ByteSpan{buf, kNoWrap, 0}, raw_bytes);
}

size_t cobs_encode_in_place(ByteSpan buf, size_t raw_bytes) {
  if (raw_bytes > kCobsInPlaceMaxBytes) return 0;
  size_t code_pos = 0;
  uint8_t code = 1;
  for (size_t i = 1; i <= raw_bytes; ++i) {
    if (buf[i] == 0) {
      buf[code_pos] = code;
      code_pos = i;
      code = 1;
    } else {
      ++code;  // at most raw_bytes + 1 <= 254 = 0xFE
    }
  }
  buf[code_pos] = code;
  return raw_bytes + 1;
}

void cobs_rx_reset(CobsRxState* st) {
  st->size_bytes = 0;
  st->code_left = 0;
  st->zero_pending = false;
  st->overflow = false;
  st->started = false;
}

namespace {

void store(CobsRxState* st, uint8_t* buf, size_t cap_bytes, uint8_t b) {
  if (st->size_bytes < cap_bytes) {
    buf[st->size_bytes++] = b;
  } else {
    st->overflow = true;
  }
}

}  // namespace

Status cobs_rx_push(CobsRxState* st, uint8_t* buf, size_t cap_bytes, uint8_t byte) {
  if (byte == 0) {
    if (!st->started) return Status::Empty;
    Status s = Status::Ok;
    if (st->overflow) {
      s = Status::Full;
    } else if (st->code_left != 0) {
      s = Status::BadLength;
    }
    const size_t kept = s == Status::Ok ? st->size_bytes : 0;
    cobs_rx_reset(st);
    st->size_bytes = kept;
    return s;
  }
  if (!st->started) {
    st->started = true;
    st->size_bytes = 0;
  }
  if (st->overflow) return Status::Empty;
  if (st->code_left == 0) {
    if (st->zero_pending) store(st, buf, cap_bytes, 0);
    st->code_left = static_cast<uint8_t>(byte - 1u);
    st->zero_pending = byte != 0xFFu;
  } else {
    store(st, buf, cap_bytes, byte);
    st->code_left = static_cast<uint8_t>(st->code_left - 1u);
  }
  return Status::Empty;
}

}  // namespace proto
}  // namespace hm

// Rationale. A COBS block is a code byte c (1..0xFF) followed by c - 1 non-zero data bytes; c <
// 0xFF means "and then a 0x00", except at the end of the frame where that zero is implied by the
// delimiter and dropped. In-place encoding works because with fewer than 254 bytes no block is
// ever full (c = 0xFF), so every data byte keeps its position shifted by the one leading code byte:
// the encoder only overwrites each 0x00 with the distance to the next one. The decoder accepts
// 0xFF blocks too (any standard COBS stream), and treats a delimiter inside a block as truncation.
