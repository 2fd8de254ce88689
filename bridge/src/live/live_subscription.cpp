// One live-view client's queue of deltas (the consumer side of LiveView's publish/subscribe).
#include <utility>

#include "hm/bridge/live/live_view.hpp"

namespace hm::live {

std::optional<std::string> Subscription::next(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lk(view_.state_mutex_);
  view_.state_cv_.wait_for(lk, timeout,
                           [&] { return view_.shut_down_ || need_snapshot_ || !queue_.empty(); });
  if (view_.shut_down_) {
    return std::nullopt;
  }
  if (need_snapshot_) {
    need_snapshot_ = false;
    queue_.clear();
    return view_.snapshot_locked();
  }
  if (queue_.empty()) {
    return std::nullopt;
  }
  std::string msg = std::move(queue_.front());
  queue_.pop_front();
  return msg;
}

bool Subscription::closed() const {
  std::lock_guard<std::mutex> lk(view_.state_mutex_);
  return view_.shut_down_;
}

uint64_t Subscription::resyncs() const {
  std::lock_guard<std::mutex> lk(view_.state_mutex_);
  return resyncs_;
}

}  // namespace hm::live
