/// @file
/// Status codes for recoverable failures, shared by the firmware core and the protocol (it lives in
/// shared/, the lowest layer; mcu/core/include/hm/core/status.hpp forwards here).
#pragma once
#include <stdint.h>

namespace hm {

/// Result of an operation that can fail in an expected way. Ok is 0 so that `if (s != Status::Ok)`
/// reads naturally; the numeric values are stable and appear on the wire in Status messages.
enum class Status : uint8_t {
  Ok = 0,
  BelowMinRange = 1,  ///< a range reading shorter than the sensor's minimum
  AboveMaxRange = 2,  ///< a range reading longer than the sensor's maximum
  Invalid = 3,        ///< input flagged invalid or outside its documented domain
  NoEcho = 4,         ///< sonar timed out
  Busy = 5,           ///< the resource is in use; try again later
  Full = 6,           ///< a fixed-capacity queue or buffer is full
  Empty = 7,          ///< nothing to read
  BadCrc = 8,         ///< frame check failed
  BadLength = 9,      ///< frame or payload has the wrong size
  BadType = 10,       ///< unknown message type
  Mismatch = 11,      ///< protocol version or schema hash differ
  OutOfWindow = 12,   ///< a coordinate lies outside the active grid window
  Timeout = 13,       ///< a deadline passed
};

}  // namespace hm
