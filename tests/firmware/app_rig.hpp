// Test rig for the firmware app on the simulated HAL, shared by hm_firmware_tests (host board) and
// hm_firmware_reduced_tests (uno board): boots the app, steps it in 1 ms ticks, plays the bridge
// with hm_proto's own encoder and decoder, and keeps every frame the firmware sent.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "hm/app/app.hpp"
#include "hm/proto/frame.hpp"
#include "hm/sim/sim_board.hpp"

namespace hm_test {

namespace proto = hm::proto;

/// One decoded frame from the firmware.
struct RxFrame {
  proto::MsgType type;
  std::vector<uint8_t> payload;
};

class AppRig {
 public:
  /// Resets the simulated board and boots the app (power-on reset cause).
  AppRig() {
    hm::sim::SimBoard::instance().reset();
    hm::app::app_init(board().time_us(), hm::app::BootInfo{0x01, 0});
  }
  ~AppRig() { board().on_trigger_fall = nullptr; }
  AppRig(const AppRig&) = delete;
  AppRig& operator=(const AppRig&) = delete;

  static hm::sim::SimBoard& board() { return hm::sim::SimBoard::instance(); }
  /// Runs the app in 1 ms steps for @p ms milliseconds, collecting its output.
  void run_ms(uint32_t ms) {
    for (uint32_t i = 0; i < ms; ++i) {
      board().advance_us(1000);
      hm::app::app_step(board().time_us());
      collect();
    }
  }
  /// Sends @p m to the firmware as a bridge would (running sequence number).
  template <typename M>
  void send(const M& m) {
    uint8_t buf[proto::kMaxWireFrameBytes];
    size_t n = 0;
    ASSERT_EQ(proto::encode_frame(m, seq_++, buf, sizeof(buf), &n), hm::Status::Ok);
    board().push_rx(buf, n);
  }
  void send_raw(const std::vector<uint8_t>& bytes) { board().push_rx(bytes.data(), bytes.size()); }
  /// Decodes everything the firmware wrote so far into frames_.
  void collect() {
    for (uint8_t b : board().take_tx()) {
      proto::Frame f;
      const hm::Status s = dec_.push(b, &f);
      if (s == hm::Status::Ok) {
        frames_.push_back({f.type, std::vector<uint8_t>(f.payload, f.payload + f.payload_bytes)});
      } else if (s != hm::Status::Empty) {
        ++bad_frames_;
      }
    }
  }
  /// The frames of type @p t received so far.
  std::vector<RxFrame> take(proto::MsgType t) const {
    std::vector<RxFrame> out;
    for (const auto& f : frames_) {
      if (f.type == t) out.push_back(f);
    }
    return out;
  }
  /// Decodes @p f's payload as M (a decode failure fails the test).
  template <typename M>
  static M decode(const RxFrame& f) {
    M m{};
    EXPECT_EQ(proto::decode_payload(f.payload.data(), f.payload.size(), &m), hm::Status::Ok);
    return m;
  }
  /// The Acks received for messages of type @p t.
  std::vector<proto::Ack> acks_of(proto::MsgType t) const {
    std::vector<proto::Ack> out;
    for (const auto& f : take(proto::MsgType::Ack)) {
      const auto a = decode<proto::Ack>(f);
      if (a.acked_type == static_cast<uint8_t>(t)) out.push_back(a);
    }
    return out;
  }
  void clear_frames() { frames_.clear(); }

  int bad_frames_ = 0;
  std::vector<RxFrame> frames_;

 private:
  uint8_t seq_ = 0;
  proto::FrameDecoder<256> dec_;
};

}  // namespace hm_test
