/// @file
/// HAL wheel encoders. The port counts in its interrupts: with quadrature encoders
/// (HM_CFG_ENCODER_QUADRATURE 1) it decodes A/B with hm::quad_step() (hm/core/encoder.hpp), so
/// counts go up and down; with single-channel encoders (0, the HandyBoard case) it counts every
/// edge of channel A and the core applies the direction of the last motor command
/// (hm::EncoderTracker). Counters are 16 bit and wrap; the core extends them to 32 bit.
#pragma once
#include <stdint.h>

namespace hm {
namespace hal {

/// Snapshot of both wheel counters, taken atomically.
struct EncoderCounts {
  uint16_t left;     ///< left counter, wrapping (two's complement signed count for quadrature)
  uint16_t right;    ///< right counter, wrapping
  uint16_t invalid;  ///< quadrature transitions with both channels changed (missed edges), wrapping
};

/// Reads both counters in one critical section into @p out (never null).
void encoder_read(EncoderCounts* out);

}  // namespace hal
}  // namespace hm
