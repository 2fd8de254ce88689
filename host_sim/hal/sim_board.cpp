// host_sim/hal: the simulated board state and its bookkeeping (see hm/sim/sim_board.hpp).
#include "hm/sim/sim_board.hpp"

#include <algorithm>

#include "hm/core/config.hpp"

namespace hm {
namespace sim {

namespace {
// True when instant a is at or after instant b on the wrapping microsecond clock.
bool reached(uint32_t now_us, uint32_t t_us) {
  return static_cast<int32_t>(now_us - t_us) >= 0;
}
}  // namespace

SimBoard& SimBoard::instance() {
  static SimBoard board;
  return board;
}

SimBoard::SimBoard() {
  reset();
}

void SimBoard::reset() {
  time_us_ = 0;
  total_us_ = 0;
  seq_ = 0;
  edges_.clear();
  triggers_.clear();
  open_trigger_.assign(HM_CFG_SONAR_COUNT, -1);
  on_trigger_fall = nullptr;
  dropped_edges = 0;
  encoders = hal::EncoderCounts{0, 0, 0};
  encoder_reads = 0;
  motor_left_duty = 0;
  motor_right_duty = 0;
  motor_sets = 0;
  servo_angle_bam = 0;
  std::fill(std::begin(adc), std::end(adc), uint16_t{0});
  uart_rx.clear();
  uart_tx.clear();
  uart_tx_capacity = HM_CFG_UART_TX_BYTES;
  uart_baud = 0;
  uart_rx_errors = 0;
  board_initialised = false;
  watchdog_enabled = false;
  watchdog_timeout_ms = 0;
  watchdog_feeds = 0;
  watchdog_last_feed_ms = 0;
  stack_free_bytes = 4096;
  critical_depth = 0;
  critical_max_depth = 0;
  critical_mismatches = 0;
}

void SimBoard::set_time_us(uint32_t t_us) {
  total_us_ += static_cast<uint32_t>(t_us - time_us_);
  time_us_ = t_us;
}

void SimBoard::advance_us(uint32_t dt_us) {
  total_us_ += dt_us;
  time_us_ += dt_us;
}

void SimBoard::inject_edge(uint8_t sensor, uint32_t t_us, uint8_t level) {
  edges_.push_back(
      PendingEdge{hal::SonarEdge{t_us, sensor, static_cast<uint8_t>(level ? 1 : 0)}, seq_++});
}

void SimBoard::inject_echo(uint8_t sensor, uint32_t rise_us, uint32_t width_us) {
  inject_edge(sensor, rise_us, 1);
  inject_edge(sensor, rise_us + width_us, 0);
}

bool SimBoard::trigger_high(uint8_t sensor) const {
  return sensor < open_trigger_.size() && open_trigger_[sensor] >= 0;
}

void SimBoard::add_encoder_counts(int32_t d_left, int32_t d_right) {
  encoders.left = static_cast<uint16_t>(encoders.left + static_cast<uint32_t>(d_left));
  encoders.right = static_cast<uint16_t>(encoders.right + static_cast<uint32_t>(d_right));
}

void SimBoard::push_rx(const uint8_t* data, size_t len) {
  uart_rx.insert(uart_rx.end(), data, data + len);
}

std::vector<uint8_t> SimBoard::take_tx() {
  std::vector<uint8_t> out(uart_tx.begin(), uart_tx.end());
  uart_tx.clear();
  return out;
}

bool SimBoard::watchdog_expired() const {
  return watchdog_enabled && time_ms() - watchdog_last_feed_ms > watchdog_timeout_ms;
}

bool SimBoard::take_edge(hal::SonarEdge* out) {
  // Earliest visible edge: smallest (t relative to now, then injection order) among reached ones.
  auto best = edges_.end();
  for (auto it = edges_.begin(); it != edges_.end(); ++it) {
    if (!reached(time_us_, it->edge.t_us)) continue;
    if (best == edges_.end()) {
      best = it;
      continue;
    }
    const int32_t d = static_cast<int32_t>(it->edge.t_us - best->edge.t_us);
    if (d < 0 || (d == 0 && it->seq < best->seq)) best = it;
  }
  if (best == edges_.end()) return false;
  *out = best->edge;
  edges_.erase(best);
  return true;
}

void SimBoard::set_trigger(uint8_t sensor, bool high) {
  int& open = open_trigger_[sensor];
  if (high) {
    if (open < 0) {
      if (trigger_log_limit_ > 0 && triggers_.size() >= 2 * trigger_log_limit_) {
        // Drop the oldest pulses, never one still open (its fall must still reach the world).
        size_t drop = triggers_.size() - trigger_log_limit_;
        for (int o : open_trigger_) {
          if (o >= 0) drop = std::min(drop, static_cast<size_t>(o));
        }
        triggers_.erase(triggers_.begin(), triggers_.begin() + static_cast<std::ptrdiff_t>(drop));
        for (int& o : open_trigger_) {
          if (o >= 0) o -= static_cast<int>(drop);
        }
      }
      triggers_.push_back(TriggerPulse{sensor, time_us_, time_us_, false});
      open = static_cast<int>(triggers_.size() - 1);
    }
    return;
  }
  if (open < 0) return;
  TriggerPulse& p = triggers_[static_cast<size_t>(open)];
  p.fall_us = time_us_;
  p.complete = true;
  open = -1;
  if (on_trigger_fall) on_trigger_fall(sensor, time_us_);
}

}  // namespace sim
}  // namespace hm
