/// @file
/// Extended strip numbers, duplicates and the missing set (strip_tracker.hpp).
#include "hm/bridge/link/strip_tracker.hpp"

namespace hm::link {

bool StripTracker::on_strip(uint16_t seq) {
  int64_t ext = seq;
  if (have_seq_) {
    const int16_t diff =
        static_cast<int16_t>(static_cast<uint16_t>(seq - static_cast<uint16_t>(high_)));
    ext = high_ + diff;
  }
  if (seen_.count(ext) != 0) {
    ++duplicates_;
    return false;
  }
  seen_.insert(ext);
  if (!have_seq_ || ext > high_) {
    if (have_seq_ && ext > high_ + 1) {
      ++seq_gaps_;
      for (int64_t k = high_ + 1; k < ext; ++k) {
        if (ext - k > kWindow) {
          ++missing_pruned_;
        } else {
          missing_.insert(k);
        }
      }
    }
    high_ = ext;
    have_seq_ = true;
  } else {
    missing_.erase(ext);
  }
  while (!seen_.empty() && *seen_.begin() < high_ - kWindow) seen_.erase(seen_.begin());
  while (!missing_.empty() && *missing_.begin() < high_ - kWindow) {
    missing_.erase(missing_.begin());
    ++missing_pruned_;
  }
  return true;
}

void StripTracker::on_board_reset(bool numbering_continues) {
  if (numbering_continues) return;
  missing_pruned_ += missing_.size();
  missing_.clear();
  seen_.clear();
  have_seq_ = true;
  high_ = -1;
}

}  // namespace hm::link
