// The board check's session against the real firmware app (the host's Mega mirror) on the
// simulated HAL.
#pragma once
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "hm/app/app.hpp"
#include "hm/bridge/check/board_check.hpp"
#include "hm/sim/sim_board.hpp"

namespace hm::check {

/// The line of @p items named @p name (a test failure and a placeholder when there is none).
inline const CheckItem& item(const std::vector<CheckItem>& items, const std::string& name) {
  for (const auto& it : items)
    if (it.item == name) return it;
  static const CheckItem none{"(missing)", Verdict::Fail, "", ""};
  ADD_FAILURE() << "no item " << name;
  return none;
}

/// The real firmware app on the simulated board, on a stand: every sonar sees a wall at its own
/// range (none for the unplugged ones), the encoders follow the duties (or against them).
struct StandRig {
  explicit StandRig(unsigned unplugged_mask, bool right_encoder_reversed)
      : check(CheckConfig{}, nullptr), unplugged(unplugged_mask), enc_rev(right_encoder_reversed) {
    sim::SimBoard& b = sim::SimBoard::instance();
    b.reset();
    b.on_trigger_fall = [this](uint8_t sensor, uint32_t fall_us) {
      if ((unplugged >> sensor) & 1u) return;
      const double range_mm = 700.0 + 150.0 * sensor;
      sim::SimBoard::instance().inject_echo(
          sensor, fall_us + 450, static_cast<uint32_t>(std::lround(range_mm * 2 / 0.34342)));
    };
    app::app_init(b.time_us(), app::BootInfo{1, 0});
  }
  ~StandRig() { sim::SimBoard::instance().on_trigger_fall = nullptr; }
  void run(double max_s) {
    sim::SimBoard& b = sim::SimBoard::instance();
    for (int i = 0; i < static_cast<int>(max_s * 1000) && check.status() == CheckStatus::Running;
         ++i) {
      b.advance_us(1000);
      if (i % 10 == 0) {
        const int32_t dl = b.motor_left_duty / 40, dr = b.motor_right_duty / 40;
        b.add_encoder_counts(dl, enc_rev ? -dr : dr);
      }
      app::app_step(b.time_us());
      now_s += 0.001;
      const std::vector<uint8_t> rx = b.take_tx();
      check.on_bytes(rx.data(), rx.size(), now_s);
      std::vector<uint8_t> tx;
      check.poll(now_s, tx);
      b.push_rx(tx.data(), tx.size());
    }
  }
  CheckSession check;
  unsigned unplugged;
  bool enc_rev;
  double now_s = 0.0;
};

}  // namespace hm::check
