/// @file
/// Evicted grid strips waiting for the bridge's StripAck. Each strip gets a sequence number when
/// queued; the oldest strip that was never sent, or was sent more than the resend period ago, is
/// offered for (re)transmission; StripAck removes it. The app defers a scroll while the queue has
/// no room (see map_follow_and_vfh); only a forced scroll near the window's edge fills the queue,
/// and then the oldest strip is dropped (and reported) so that mapping goes on while the link is
/// down, at the cost of the bridge losing the oldest evicted cells.
/// The app keeps its one queue in RAM the C runtime does not clear at start-up (HM_NOINIT), sealed
/// with a checksum: after a watchdog or external reset restore() keeps the strips not yet acked
/// and the numbering, so they are sent again and the new boot's strips continue the old boot's
/// numbers under the same epoch (Hello::strip_epoch tells the bridge). A power loss still loses
/// them.
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "hm/app/app_config.hpp"
#include "hm/core/grid.hpp"
#include "hm/core/status.hpp"
#include "hm/proto/messages.hpp"

namespace hm {
namespace app {

/// One queued strip, packed as on the wire.
struct QueuedStrip {
  uint16_t seq;      ///< GridStrip::strip_seq
  int16_t x0_cells;  ///< world cell of the first cell
  int16_t y0_cells;
  uint8_t axis;  ///< proto::StripAxis value
  uint8_t len;   ///< cells, 1..kStripMaxCells
  uint8_t packed[kStripPackedBytes];
  uint32_t sent_ms;  ///< time of the last transmission
  bool used;
  bool sent;  ///< sent at least once
};

/// Fixed-capacity queue of kStripQueueLen strips. Trivially constructible on purpose (no
/// constructor: a start-up constructor would clear the retained copy); call clear() or restore()
/// before use.
class StripQueue {
 public:
  /// Empties the queue; the next strip gets sequence number 0, under a new epoch.
  void clear();
  /// At start-up after a reset that kept RAM (anything but a power-on, @p reset_cause_flags as in
  /// Hello): keeps the queue and its numbering when its magic and checksum are intact, every strip
  /// marked to be sent again, and returns true. Otherwise (power-on, damaged or never written)
  /// clears it and returns false.
  bool restore(uint8_t reset_cause_flags);
  /// Queues @p s (its len must be <= kStripMaxCells, else Status::Invalid and nothing queued).
  /// Returns Ok, or Full when the oldest strip had to be dropped to make room (its sequence
  /// number in *@p dropped_seq; the new strip is queued either way).
  Status push(const EvictedStrip& s, uint16_t* dropped_seq);
  /// The strip to send at @p now_ms (ms): the oldest never sent, else the oldest sent at least
  /// @p resend_ms ago; nullptr when none is due.
  const QueuedStrip* due(uint32_t now_ms, uint16_t resend_ms) const;
  /// Records that @p s (from due()) was transmitted at @p now_ms; any other pointer is a
  /// programming error (HM_ASSERT 0x0A41).
  void mark_sent(const QueuedStrip* s, uint32_t now_ms);
  /// Removes the strip with sequence @p seq; returns false when it is not queued (late or
  /// duplicate ack).
  bool ack(uint16_t seq);
  /// Strips queued.
  uint8_t size() const;
  /// Sequence number the next queued strip gets.
  uint16_t next_seq() const { return next_seq_; }
  /// Names the numbering: kept by restore(), changed by clear() (Hello::strip_epoch).
  uint8_t epoch() const { return epoch_; }
  /// Bytes from the queue's start that its checksum protects, the checksum included.
  static size_t sealed_bytes();
  /// Fills the wire message for @p s.
  static void to_message(const QueuedStrip& s, proto::GridStrip* out);

 private:
  /// CRC-16 over every member before crc_ (magic, epoch, numbering, slots).
  uint16_t checksum() const;
  void seal() { crc_ = checksum(); }

  uint16_t magic_;  // first member: checksum() starts here
  uint16_t next_seq_;
  uint8_t epoch_;
  QueuedStrip q_[kStripQueueLen];
  uint16_t crc_;
};

}  // namespace app
}  // namespace hm
