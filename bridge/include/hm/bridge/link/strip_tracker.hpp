/// @file
/// StripTracker: which of the firmware's evicted strips the bridge has, by extended sequence
/// number. The firmware numbers its GridStrips with a 16-bit counter from 0 at each boot and
/// resends a strip until it is acknowledged, so the bridge sees retransmissions, reordering after a
/// loss, and gaps. The tracker widens each number to 64 bits relative to the newest one (a jump of
/// less than half the counter either way), answers "new or duplicate", and keeps the numbers
/// skipped so far that have not arrived (the missing set), both within a window behind the newest.
#pragma once
#include <cstdint>
#include <set>

namespace hm::link {

/// Strip bookkeeping of one firmware numbering (a boot, or boots that continue it; see
/// on_board_reset()). Not thread-safe.
class StripTracker {
 public:
  /// Strip numbers remembered behind the newest (older ones leave the sets and, if still missing,
  /// stay counted as missing for good).
  static constexpr int64_t kWindow = 4096;

  /// Records strip number @p seq (the firmware's 16-bit strip_seq). Returns true when this strip is
  /// new (apply it), false for a retransmission of one already seen.
  bool on_strip(uint16_t seq);
  /// The firmware rebooted. With @p numbering_continues (same Hello::strip_epoch: it kept its
  /// unacked strips across the reset) nothing changes: its strips are numbered on from the old
  /// boot's and a resent one already seen is a duplicate. Otherwise its numbering restarts at 0, so
  /// a first strip k > 0 means 0..k-1 were lost; strips missing from the old boot stay counted in
  /// missing().
  void on_board_reset(bool numbering_continues = false);

  /// Strips skipped and never received so far (current window plus those that left it or belong
  /// to earlier boots).
  uint64_t missing() const { return missing_.size() + missing_pruned_; }
  /// Times the numbering jumped ahead by more than one.
  uint64_t seq_gaps() const { return seq_gaps_; }
  /// Retransmissions of strips already seen.
  uint64_t duplicates() const { return duplicates_; }
  /// Newest extended number seen in this boot (-1 right after a reset, 0 before any strip).
  int64_t newest() const { return high_; }

 private:
  bool have_seq_ = false;
  int64_t high_ = 0;
  std::set<int64_t> seen_;
  std::set<int64_t> missing_;
  uint64_t missing_pruned_ = 0;
  uint64_t seq_gaps_ = 0;
  uint64_t duplicates_ = 0;
};

}  // namespace hm::link
