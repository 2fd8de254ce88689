// UART wire-rate pacing (see uart_wire.hpp).
#include "hm/sim/uart_wire.hpp"

#include <algorithm>

namespace hm::sim {
namespace {

constexpr uint64_t kByteUs = 1000000u;  // one byte's credit: 1e6 byte-microseconds / s

}  // namespace

void UartWire::earn_step() {
  const uint64_t cap = per_step_ + kByteUs;
  up_credit_ = std::min(up_credit_ + per_step_, cap);
  down_credit_ = std::min(down_credit_ + per_step_, cap);
}

size_t UartWire::take_up(size_t waiting) {
  const size_t n = std::min<size_t>(waiting, static_cast<size_t>(up_credit_ / kByteUs));
  up_credit_ -= static_cast<uint64_t>(n) * kByteUs;
  bytes_up_ += n;
  return n;
}

size_t UartWire::take_down(size_t max_bytes) {
  const size_t waiting = std::min(down_queue_.size() - down_head_, max_bytes);
  const size_t n = std::min<size_t>(waiting, static_cast<size_t>(down_credit_ / kByteUs));
  down_credit_ -= static_cast<uint64_t>(n) * kByteUs;
  return n;
}

void UartWire::pop_down(size_t n) {
  down_head_ += n;
  bytes_down_ += n;
  if (down_head_ == down_queue_.size()) {
    down_queue_.clear();
    down_head_ = 0;
  } else if (down_head_ > 65536) {
    down_queue_.erase(down_queue_.begin(),
                      down_queue_.begin() + static_cast<std::ptrdiff_t>(down_head_));
    down_head_ = 0;
  }
}

}  // namespace hm::sim

// Rationale
// - 115200 8N1 carries 11520 bytes/s; each direction earns step_us * 11520 / 1e6 bytes per step,
//   kept as integer credit in byte-microseconds so there is no rounding drift, with at most one
//   step and one byte saved up, the way a real wire cannot burst after a silence.
// - The simavr target paces only the downstream bytes here: the emulated USART already emits its
//   own bytes at the baud rate it was programmed with.
