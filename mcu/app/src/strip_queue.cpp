// Strip retransmission queue (see strip_queue.hpp).
// HM_ASSERT ids of this file: 0x0A41 mark_sent() with a pointer not from due().
#include "hm/app/strip_queue.hpp"

#include <stddef.h>
#include <string.h>

#include "hm/core/assert.hpp"
#include "hm/proto/crc.hpp"

namespace hm {
namespace app {
namespace {

/// "SQ": a queue written by this firmware (any other value: RAM never written, or lost).
constexpr uint16_t kQueueMagic = 0x5351u;

}  // namespace

void StripQueue::clear() {
  // A new name for the new numbering: after a power-on epoch_ held whatever the RAM came up with.
  const uint8_t epoch = static_cast<uint8_t>(epoch_ + 1u);
  memset(this, 0, sizeof(*this));  // padding included: the checksum reads every byte
  magic_ = kQueueMagic;
  epoch_ = epoch;
  seal();
}

size_t StripQueue::sealed_bytes() {
  return offsetof(StripQueue, crc_) + sizeof(uint16_t);
}

bool StripQueue::restore(uint8_t reset_cause_flags) {
  if ((reset_cause_flags & proto::kResetPowerOn) != 0 || magic_ != kQueueMagic ||
      crc_ != checksum()) {
    clear();
    return false;
  }
  for (uint8_t i = 0; i < kStripQueueLen; ++i) {
    q_[i].sent = false;  // the old boot's transmissions may not have arrived: send them all again
    q_[i].sent_ms = 0;
  }
  seal();
  return true;
}

uint16_t StripQueue::checksum() const {
  // Every byte from magic_ up to crc_ (no padding on the AVR; on the host clear() zeroes it and
  // fields are only ever assigned one by one, or the whole queue copied).
  static_assert(offsetof(StripQueue, magic_) == 0, "the checksum starts at magic_");
  return proto::crc16(reinterpret_cast<const uint8_t*>(this), offsetof(StripQueue, crc_));
}

Status StripQueue::push(const EvictedStrip& s, uint16_t* dropped_seq) {
  if (s.len == 0 || s.len > kStripMaxCells) return Status::Invalid;
  Status result = Status::Ok;
  uint8_t slot = kStripQueueLen;
  uint8_t oldest = 0;
  for (uint8_t i = 0; i < kStripQueueLen; ++i) {
    if (!q_[i].used) {
      if (slot == kStripQueueLen) slot = i;
    } else if (!q_[oldest].used || static_cast<uint16_t>(next_seq_ - q_[i].seq) >
                                       static_cast<uint16_t>(next_seq_ - q_[oldest].seq)) {
      oldest = i;
    }
  }
  if (slot == kStripQueueLen) {
    slot = oldest;
    *dropped_seq = q_[oldest].seq;
    result = Status::Full;
  }
  QueuedStrip& e = q_[slot];
  e.seq = next_seq_++;
  e.x0_cells = s.x0_cells;
  e.y0_cells = s.y0_cells;
  e.axis = s.axis == kStripAlongY ? static_cast<uint8_t>(proto::StripAxis::Column)
                                  : static_cast<uint8_t>(proto::StripAxis::Row);
  e.len = s.len;
  memset(e.packed, 0, sizeof(e.packed));
  memcpy(e.packed, s.packed, (s.len + 1u) / 2u);
  if (s.len & 1u) e.packed[s.len / 2u] = static_cast<uint8_t>(e.packed[s.len / 2u] & 0x0Fu);
  e.sent_ms = 0;
  e.used = true;
  e.sent = false;
  seal();
  return result;
}

const QueuedStrip* StripQueue::due(uint32_t now_ms, uint16_t resend_ms) const {
  const QueuedStrip* best = nullptr;
  bool best_fresh = false;
  for (uint8_t i = 0; i < kStripQueueLen; ++i) {
    const QueuedStrip& e = q_[i];
    if (!e.used) continue;
    const bool fresh = !e.sent;
    if (!fresh && now_ms - e.sent_ms < resend_ms) continue;
    // Never-sent strips first, then by age (sequence distance from the newest).
    if (best == nullptr || (fresh && !best_fresh) ||
        (fresh == best_fresh &&
         static_cast<uint16_t>(next_seq_ - e.seq) > static_cast<uint16_t>(next_seq_ - best->seq))) {
      best = &e;
      best_fresh = fresh;
    }
  }
  return best;
}

void StripQueue::mark_sent(const QueuedStrip* s, uint32_t now_ms) {
  HM_ASSERT(0x0A41, s >= q_ && s < q_ + kStripQueueLen);
  QueuedStrip* e = &q_[s - q_];
  e->sent = true;
  e->sent_ms = now_ms;
  seal();
}

bool StripQueue::ack(uint16_t seq) {
  for (uint8_t i = 0; i < kStripQueueLen; ++i) {
    if (q_[i].used && q_[i].seq == seq) {
      q_[i].used = false;
      seal();
      return true;
    }
  }
  return false;
}

uint8_t StripQueue::size() const {
  uint8_t n = 0;
  for (uint8_t i = 0; i < kStripQueueLen; ++i) n = static_cast<uint8_t>(n + (q_[i].used ? 1u : 0u));
  return n;
}

void StripQueue::to_message(const QueuedStrip& s, proto::GridStrip* out) {
  memset(out, 0, sizeof(*out));
  out->strip_seq = s.seq;
  out->origin_x_cells = s.x0_cells;
  out->origin_y_cells = s.y0_cells;
  out->axis = s.axis;
  out->length_cells = s.len;
  memcpy(out->cells_packed, s.packed, (s.len + 1u) / 2u);
}

}  // namespace app
}  // namespace hm

// Rationale: a strip lost for good costs the bridge one row of cells it had already seen, while a
// window that cannot scroll maps the robot's surroundings into the wrong cells; so a full queue
// drops the oldest strip (reported as EventId::StripDropped) rather than blocking the scroll.
// Retention: the checksum covers the whole queue, epoch and numbering included (a queue restored
// with a wrong number would make the bridge take a new strip for a duplicate), so every change
// reseals it: one CRC over 5 + kStripQueueLen * (14 + kStripPackedBytes) bytes per strip queued,
// sent or acked (Mega: 329 B; a few strips a second). The epoch lets the bridge tell "this boot
// goes on with the last boot's numbers" from "with the numbers of a boot before that one, which
// restarted them and died before it could say so". Eight bits: each clear() moves it on by one,
// and after a power-on (where it starts from whatever the RAM holds) the reset cause tells the
// bridge as well; only a power-on whose numbering a later watchdog reset continues before the
// bridge heard it, with an epoch that came up equal to the old one (1 in 256), fools it. Checking
// the power-on bit as well keeps a queue out of RAM whose content after power-up is undefined (a 1
// in 65536 chance of a matching checksum is not zero).
