// The firmware's UART line at 115200 baud 8N1, as the targets pace it: byte credit per direction
// earned each step, and the queue of bytes a link peer has sent toward the firmware.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace hm::sim {

/// UART payload rate at 115200 baud 8N1 (10 bits per byte), bytes/s.
constexpr uint32_t kUartBytesPerS = 11520;

/// Wire-rate pacing of both directions of one UART, stepped with the simulation.
class UartWire {
 public:
  /// @p step_us: the simulation step (> 0) after which earn_step() is called, us.
  explicit UartWire(uint32_t step_us)
      : per_step_(static_cast<uint64_t>(step_us) * kUartBytesPerS) {}

  /// Earns one step of wire time in each direction (at most one step and one byte saved up).
  void earn_step();
  /// How many of @p waiting firmware -> peer bytes the wire carries now; spends their credit.
  size_t take_up(size_t waiting);

  /// Bytes on their way to the firmware: a peer appends here (LinkPeer::to_firmware).
  std::vector<uint8_t>& down_queue() { return down_queue_; }
  /// How many queued peer -> firmware bytes (at most @p max_bytes) the wire carries now; spends
  /// their credit. They start at down_front(); release them with pop_down().
  size_t take_down(size_t max_bytes);
  /// The first queued byte toward the firmware (valid while bytes are queued).
  const uint8_t* down_front() const { return down_queue_.data() + down_head_; }
  /// Removes @p n delivered bytes (n <= queued) from the front of the queue.
  void pop_down(size_t n);

  /// Bytes that went each way through take_up() / pop_down() so far.
  uint64_t bytes_up() const { return bytes_up_; }
  uint64_t bytes_down() const { return bytes_down_; }

 private:
  uint64_t per_step_;         // byte-microseconds earned per step
  uint64_t up_credit_ = 0;    // byte-microseconds of wire time, firmware -> peer
  uint64_t down_credit_ = 0;  // peer -> firmware
  std::vector<uint8_t> down_queue_;
  size_t down_head_ = 0;
  uint64_t bytes_up_ = 0;
  uint64_t bytes_down_ = 0;
};

}  // namespace hm::sim
