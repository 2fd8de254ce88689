/// @file
/// Evicted grid strips waiting for the bridge's StripAck. Each strip gets a sequence number when
/// queued; the oldest strip that was never sent, or was sent more than the resend period ago, is
/// offered for (re)transmission; StripAck removes it. The app defers a scroll while the queue has
/// no room (see map_follow_and_vfh); only a forced scroll near the window's edge fills the queue,
/// and then the oldest strip is dropped (and reported) so that mapping goes on while the link is
/// down, at the cost of the bridge losing the oldest evicted cells.
#pragma once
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

/// Fixed-capacity queue of kStripQueueLen strips.
class StripQueue {
 public:
  StripQueue() { clear(); }
  /// Empties the queue; the next strip gets sequence number 0.
  void clear();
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
  /// Fills the wire message for @p s.
  static void to_message(const QueuedStrip& s, proto::GridStrip* out);

 private:
  QueuedStrip q_[kStripQueueLen];
  uint16_t next_seq_;
};

}  // namespace app
}  // namespace hm
