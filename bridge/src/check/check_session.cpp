// CheckSession: the board check's link, command and watching of the test (judgement:
// board_check.cpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "hm/bridge/check/board_check.hpp"
#include "hm/bridge/geometry/geometry.hpp"
#include "hm/bridge/link/wire.hpp"
#include "hm/status.hpp"

namespace hm::check {

namespace {

// The turn test reads the ring at its bearings only; the cone width plays no part.
constexpr double kMountHalfAngleRad = 0.2;
// Timing of the still windows, against the firmware's self-test (mcu/core/self_test.hpp
// kSelfTestDefaults: each wheel driven 600 ms, then 800 ms still). A stopped wheel coasts for
// about a tenth of a second; the first still window is the end of the sonar phase, the last one
// the time after the report (the firmware is Idle then, the robot stands).
constexpr uint32_t kCoastMs = 150;
constexpr uint32_t kStillMs = 1500;

std::string board_of(const proto::Hello& h) {
  return std::string(h.board_name, strnlen(h.board_name, sizeof(h.board_name)));
}

std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.0f s", s);
  return b;
}

/// True when firmware time a is before b (wrap-safe).
bool before(uint32_t a, uint32_t b) {
  return static_cast<int32_t>(a - b) < 0;
}

}  // namespace

CheckSession::CheckSession(const CheckConfig& cfg, std::function<void(const std::string&)> log)
    : cfg_(cfg), log_(std::move(log)), session_(link::SessionConfig{}, log_) {}

void CheckSession::on_bytes(const uint8_t* data, size_t n, double now_s) {
  if (start_s_ < 0.0) start_s_ = now_s;
  now_s_ = now_s;
  session_.on_bytes(data, n, now_s, *this);
}

void CheckSession::on_transport_reopened(double now_s) {
  session_.on_transport_reopened(now_s);
  // The Hello that answers our HelloRequest is no reset. The board stopped the test when the
  // link went silent: it is started again, from the sonars.
  reopened_ = true;
  if (status_ != CheckStatus::Running || have_report_) return;
  mode_sent_s_ = mode_acked_s_ = -1.0;
  readings_.clear();
  motors_.clear();
  phase_logged_ = 0;
}

void CheckSession::end(CheckStatus s, const std::string& why) {
  if (status_ != CheckStatus::Running) return;
  status_ = s;
  failure_ = why;
  if (log_ && !why.empty()) log_("check: " + why);
}

void CheckSession::poll(double now_s, std::vector<uint8_t>& tx) {
  if (start_s_ < 0.0) start_s_ = now_s;
  if (status_ != CheckStatus::Running) return;
  session_.request_hello_if_due(now_s);
  session_.ping_if_due(now_s);
  if (!session_.linked() && !session_.handshake_error().empty()) {
    end(CheckStatus::Refused,
        session_.handshake_error() + " (flash the firmware built from this source tree)");
  } else if (!session_.linked() && mode_sent_s_ < 0.0 && now_s - start_s_ > cfg_.link_timeout_s) {
    end(CheckStatus::Timeout, "no Hello from the board in " + seconds(cfg_.link_timeout_s) +
                                  ": is the firmware flashed, the port right, the baud 115200?");
  }
  if (status_ != CheckStatus::Running) return;
  if (session_.linked() && mode_acked_s_ < 0.0 &&
      (mode_sent_s_ < 0.0 || now_s - mode_sent_s_ >= cfg_.mode_resend_s)) {
    proto::Mode m{};
    m.mode = static_cast<uint8_t>(proto::RobotMode::SelfTest);
    session_.send(m);
    if (mode_sent_s_ < 0.0 && log_)
      log_(
          "self-test started: sonars first (keep the robot still, 0.3-3 m from walls), then "
          "each wheel alone for 0.6 s");
    mode_sent_s_ = now_s;
  }
  if (mode_acked_s_ >= 0.0 && !have_report_ && now_s - mode_acked_s_ > cfg_.test_timeout_s) {
    end(CheckStatus::Timeout, "no self-test report " + seconds(cfg_.test_timeout_s) +
                                  " after the board took the command");
  }
  if (have_report_) {
    const uint32_t end_ms = still_end_ms();
    const bool still_read = end_ms != 0 && !before(last_telemetry_ms_, end_ms);
    if (still_read || now_s - report_s_ >= cfg_.still_after_max_s) finish_judged();
  }
  session_.flush(tx);
}

void CheckSession::on_hello(const proto::Hello& h, double /*now_s*/) {
  if (reopened_) {
    reopened_ = false;
    return;
  }
  if (mode_acked_s_ >= 0.0) {
    const bool brown_out = (h.reset_cause_flags & proto::kResetBrownOut) != 0;
    end(CheckStatus::BoardReset,
        std::string("the board reset during the self-test") +
            (brown_out ? " (brown-out: its supply dipped when a motor started; power the motors "
                         "from their own supply)"
                       : " (reset cause flags " + std::to_string(h.reset_cause_flags) +
                             "): check its supply and reset wiring"));
    return;
  }
  if (log_)
    log_("board '" + board_of(h) + "', " + std::to_string(h.sonar_count) + " sonar(s), protocol " +
         std::to_string(h.protocol_version));
}

void CheckSession::on_ack(const proto::Ack& a) {
  if (a.acked_type != static_cast<uint8_t>(proto::MsgType::Mode) || mode_acked_s_ >= 0.0) return;
  if (a.result == static_cast<uint8_t>(Status::Invalid)) {
    end(CheckStatus::NoSelfTest,
        "the firmware refused the self-test: this image has none (on the Uno, flash the check "
        "image: cmake --build --preset avr-uno --target flash-check; flash handymap-fw again "
        "afterwards to map)");
    return;
  }
  if (a.result != static_cast<uint8_t>(Status::Ok)) {
    mode_sent_s_ = -1.0;  // refused for another reason (a damaged frame): sent again
    return;
  }
  mode_acked_s_ = mode_sent_s_;
}

void CheckSession::on_telemetry(const proto::Telemetry& t, double /*now_s*/) {
  if (mode_acked_s_ < 0.0) return;
  last_telemetry_ms_ = t.time_ms;
  motors_.push_back({t.time_ms, t.motor_left_permille, t.motor_right_permille, t.heading_bam});
  const int phase = t.motor_left_permille != 0 ? 1 : (t.motor_right_permille != 0 ? 2 : 0);
  if (phase > phase_logged_ && log_) {
    log_(phase == 1 ? "self-test: sonars done; left wheel forward"
                    : "self-test: right wheel forward");
    phase_logged_ = phase;
  }
}

void CheckSession::on_scan(const proto::SonarScan& s) {
  if (mode_acked_s_ < 0.0) return;
  for (uint8_t i = 0; i < s.count && i < proto::SonarScan::kMaxReadings; ++i) {
    const proto::SonarReading& r = s.readings[i];
    if (r.status != static_cast<uint8_t>(Status::Ok)) continue;
    readings_.push_back({s.time_ms + r.dt_ms, r.sensor_index, r.range_mm / 1000.0});
  }
}

void CheckSession::on_strip(const proto::GridStrip& /*s*/) {}

void CheckSession::on_sonar_mounts(const proto::SonarMounts& m) {
  mounts_ = link::sonar_mounts(m, kMountHalfAngleRad);
}

void CheckSession::on_self_test(const proto::SelfTestReport& r) {
  if (have_report_ || mode_acked_s_ < 0.0) return;
  report_ = r;
  have_report_ = true;
  report_s_ = now_s_;
  if (log_) log_("self-test report received; reading the still sonars once more");
}

RangeProfile CheckSession::profile(uint32_t from_ms, uint32_t to_ms) const {
  std::vector<std::vector<double>> by_index(mounts_.size());
  for (const Reading& r : readings_) {
    if (r.index >= by_index.size() || before(r.time_ms, from_ms) || before(to_ms, r.time_ms))
      continue;
    by_index[r.index].push_back(r.range_m);
  }
  RangeProfile p(mounts_.size());
  for (size_t i = 0; i < by_index.size(); ++i) p[i] = median_range(by_index[i]);
  return p;
}

namespace {

/// The wheel runs as the Telemetry's duties show them, with the firmware's heading in each of
/// the three still windows.
struct Runs {
  bool complete = false;
  uint32_t last_still = 0, l_on = 0, l_off = 0, r_on = 0, r_off = 0, mid_end = 0;
  uint16_t h_before = 0, h_mid = 0, h_after = 0;
};

template <typename Sample>
Runs find_runs(const std::vector<Sample>& motors) {
  Runs r;
  int stage = 0;
  for (const Sample& m : motors) {
    const bool left = m.left_permille != 0, right = m.right_permille != 0;
    if (stage == 0 && left && !right) {
      r.l_on = m.time_ms;
      stage = 1;
    } else if (stage == 0) {
      r.last_still = m.time_ms;
      r.h_before = m.heading_bam;
    } else if (stage == 1 && !left) {
      r.l_off = m.time_ms;
      stage = 2;
    } else if (stage == 2 && !right && !left) {
      r.h_mid = m.heading_bam;
      r.mid_end = m.time_ms;
    } else if (stage == 2 && right) {
      r.r_on = m.time_ms;
      stage = 3;
    } else if (stage == 3 && !right) {
      r.r_off = m.time_ms;
      stage = 4;
    } else if (stage == 4) {
      r.h_after = m.heading_bam;
    }
  }
  r.complete = stage == 4;
  return r;
}

}  // namespace

uint32_t CheckSession::still_end_ms() const {
  const Runs r = find_runs(motors_);
  return r.complete ? r.r_off + kCoastMs + kStillMs : 0;
}

void CheckSession::finish_judged() {
  // Still windows: before the left run, between the runs (after the coasting), after the right.
  const Runs r = find_runs(motors_);
  if (r.complete && !mounts_.empty()) {
    const RangeProfile before_left = profile(r.l_on - kStillMs, r.last_still);
    const RangeProfile mid = profile(r.l_off + kCoastMs, r.mid_end);
    const RangeProfile after = profile(r.r_off + kCoastMs, r.r_off + kCoastMs + kStillMs);
    // The size of each turn as the encoders have it (its sign may be wrong: that is the question).
    const auto turn = [](uint16_t from, uint16_t to) {
      return std::fabs(geo::rad_of_bam(static_cast<uint16_t>(to - from)));
    };
    evidence_.run[0] = estimate_rotation(mounts_, before_left, mid, turn(r.h_before, r.h_mid));
    evidence_.run[1] = estimate_rotation(mounts_, mid, after, turn(r.h_mid, r.h_after));
  }
  // Echoes per physical sonar: a swept sonar's readings are indexed by servo step.
  const proto::Hello& h = session_.hello();
  const bool swept = h.sonar_count == 1 && mounts_.size() > 1;
  evidence_.echoes_seen.assign(std::max<size_t>(h.sonar_count, 1), 0);
  for (const Reading& rd : readings_) {
    const size_t sensor = swept ? 0 : rd.index;
    if (sensor < evidence_.echoes_seen.size()) ++evidence_.echoes_seen[sensor];
  }
  items_ = judge_self_test(h, report_, evidence_);
  status_ = CheckStatus::Done;
}

}  // namespace hm::check
