/// @file
/// Consistent Overhead Byte Stuffing (Cheshire & Baker, 1999): removes every 0x00 from a block so
/// that 0x00 can delimit frames. A block of n <= 253 bytes always encodes to exactly n + 1 bytes.
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "hm/proto/wire.hpp"
#include "hm/status.hpp"

namespace hm {
namespace proto {

/// Largest block cobs_encode_in_place() accepts (runs never reach 254 non-zero bytes, so no 0xFF
/// code byte and no shifting is needed).
constexpr size_t kCobsInPlaceMaxBytes = 253;

/// COBS-encodes, in place, the @p raw_bytes bytes stored at buf[1 .. raw_bytes] (buf[0] is scratch
/// for the first code byte). Afterwards buf[0 .. raw_bytes] holds the encoded block (no 0x00, no
/// delimiter). Returns the encoded size raw_bytes + 1, or 0 when raw_bytes > kCobsInPlaceMaxBytes
/// (buffer untouched).
size_t cobs_encode_in_place(uint8_t* buf, size_t raw_bytes);
/// cobs_encode_in_place() over a run that may wrap (@p buf[0 .. raw_bytes], e.g. in a ring).
size_t cobs_encode_in_place(ByteSpan buf, size_t raw_bytes);

/// Receive state of a streaming COBS decoder (size-free: the bytes go to a caller's buffer).
struct CobsRxState {
  size_t size_bytes;  ///< decoded bytes stored so far in the current frame
  uint8_t code_left;  ///< data bytes left in the current block; 0 = next byte is a code byte
  bool zero_pending;  ///< the current block ends with an implicit 0x00 (code < 0xFF)
  bool overflow;      ///< the frame outgrew the buffer; discard it until the next delimiter
  bool started;       ///< at least one byte of the current frame was received
};

/// Resets @p st to "between frames".
void cobs_rx_reset(CobsRxState* st);

/// Feeds one received @p byte to the decoder @p st, which stores decoded bytes into @p buf
/// (capacity @p cap_bytes). Returns:
///   Status::Empty      byte consumed, no frame ended (also for an empty frame: 0x00 0x00);
///   Status::Ok         a 0x00 delimiter ended a well-formed frame of st->size_bytes bytes in buf;
///   Status::Full       a delimiter ended a frame that did not fit (its bytes were discarded);
///   Status::BadLength  a delimiter arrived inside a block (truncated frame).
/// After Ok/Full/BadLength the state is reset for the next frame, but buf keeps the Ok frame's
/// bytes until the next byte is pushed.
Status cobs_rx_push(CobsRxState* st, uint8_t* buf, size_t cap_bytes, uint8_t byte);

}  // namespace proto
}  // namespace hm
