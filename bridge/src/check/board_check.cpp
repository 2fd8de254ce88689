#include "hm/bridge/check/board_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "hm/bridge/check/board_pins_gen.hpp"
#include "hm/bridge/geometry/geometry.hpp"
#include "hm/bridge/link/wire.hpp"
#include "hm/status.hpp"

namespace hm::check {

namespace {

constexpr const char* kWheelName[2] = {"left", "right"};
constexpr uint32_t kAvccMv = 5000;

std::string board_of(const proto::Hello& h) {
  return std::string(h.board_name, strnlen(h.board_name, sizeof(h.board_name)));
}

/// "D50" or, when the table lacks the wire, the wire's name itself.
std::string pin(const std::string& board, const std::string& key) {
  const std::string p = header_pin(board, key);
  return p.empty() ? key : p;
}

std::string fmt(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof(b), f, a);
  return b;
}

std::string signed_counts(int c) {
  return (c > 0 ? "+" : "") + std::to_string(c);
}

std::string turn_text(const RotationEstimate& r) {
  if (!r.known) return "";
  return std::string(", the sonars saw the robot turn ") +
         (r.yaw_rad > 0 ? "counter-clockwise" : "clockwise");
}

CheckItem judge_sonar(const std::string& board, int i, const proto::SelfTestSonar& s,
                      int echoes_seen, bool swept, const JudgeConfig& cfg) {
  CheckItem it;
  it.item = "sonar " + std::to_string(i);
  const std::string echo = pin(board, "sonar " + std::to_string(i) + " echo");
  const std::string trig = pin(board, "sonar " + std::to_string(i) + " trigger");
  it.measured = std::to_string(s.echoes) + " of " + std::to_string(s.pings) + " pings echoed";
  if (s.echoes > 0)
    it.measured += ", " + std::to_string(s.min_mm) + "-" + std::to_string(s.max_mm) + " mm";
  if (s.pings == 0) {
    it.verdict = Verdict::Fail;
    it.hint =
        "never fired: the firmware's sonar schedule did not reach it (a firmware built for "
        "fewer sonars?)";
  } else if (s.echoes == 0 && echoes_seen > 0) {
    it.measured += "; " + std::to_string(echoes_seen) + " echoes once the robot had turned";
    it.hint = "nothing in range in its first direction; its wiring works";
  } else if (s.echoes == 0) {
    it.verdict = Verdict::Fail;
    it.hint = "no echo in " + std::to_string(s.pings) + " pings: check ECHO on " + echo +
              " and TRIG on " + trig + " (and its 5V / GND), or nothing is within 4 m " +
              (swept ? "of the sweep" : "in its direction");
  } else if (s.echoes < cfg.min_echo_fraction * s.pings) {
    it.verdict = Verdict::Fail;
    it.hint = "intermittent: a loose ECHO (" + echo + ") or TRIG (" + trig +
              ") wire, or a target at the edge of its range";
  }
  return it;
}

CheckItem judge_wheel(const std::string& board, int w, const proto::SelfTestReport& r,
                      const RotationEstimate& turn, const JudgeConfig& cfg) {
  const bool quad = (r.flags & proto::kSelfTestQuadrature) != 0;
  const std::string side = kWheelName[w], other = kWheelName[1 - w];
  const int driven = r.run_counts[w][w], cross = r.run_counts[w][1 - w];
  // Driven forward alone, the left wheel turns the robot clockwise, the right counter-clockwise.
  const double forward_sign = w == 0 ? -1.0 : 1.0;
  const bool turned_forward = turn.known && turn.yaw_rad * forward_sign > 0;
  const bool turned_backward = turn.known && turn.yaw_rad * forward_sign < 0;
  const std::string enc_a = pin(board, "encoder " + side + " A");
  const std::string enc_b = pin(board, "encoder " + side + " B");
  const std::string pwm = pin(board, "motor " + side + " PWM");
  const std::string dir = pin(board, "motor " + side + " direction");
  const std::string swap_leads = "swap the " + side +
                                 " motor's two leads on the driver (or its "
                                 "direction logic on " +
                                 dir + ")";
  const std::string swap_enc = "swap encoder " + side + " A and B (" + enc_a + ", " + enc_b + ")";
  CheckItem it;
  it.item = side + " wheel";
  it.measured = signed_counts(driven) + " counts (" + other + " encoder " + signed_counts(cross) +
                ")" + turn_text(turn);
  if (!quad) it.measured += "; single-channel encoder: its direction is the motor command's";
  if (std::abs(driven) < cfg.min_counts && std::abs(cross) >= cfg.min_counts) {
    it.verdict = Verdict::Fail;
    it.hint = "the " + other + " encoder counted while the " + side + " wheel ran: the encoders " +
              "(or the motors) are swapped between the sides: check encoder " + side +
              " A / B on " + enc_a + " / " + enc_b + " and motor " + side + " PWM on " + pwm;
  } else if (std::abs(driven) < cfg.min_counts) {
    it.verdict = Verdict::Fail;
    it.hint = "no counts: check the motor (PWM on " + pwm + ", direction on " + dir +
              ", the driver's motor supply); if the wheel turned, check encoder " + side +
              " A / B on " + enc_a + " / " + enc_b + " and its 5V";
  } else if (std::abs(cross) >= std::max(cfg.min_counts, std::abs(driven) / 4)) {
    it.verdict = Verdict::Fail;
    it.hint = "the " + other + " wheel turned too: both motors on one driver channel? Check PWM " +
              pwm + " and " + pin(board, "motor " + other + " PWM");
  } else if (quad && driven < 0) {
    it.verdict = Verdict::Fail;
    if (turned_forward) {
      it.hint = "the wheel ran forwards but its encoder counted backwards: " + swap_enc;
    } else if (turned_backward) {
      it.hint = "the wheel ran backwards: the motor is wired backwards: " + swap_leads;
    } else {
      it.hint = "counted backwards while driven forwards: if the wheel turned backwards, " +
                swap_leads + "; if it turned forwards, " + swap_enc;
    }
  } else if (turned_backward) {
    it.verdict = Verdict::Fail;
    it.hint = quad ? "the wheel ran backwards and its encoder counted forwards: the motor and the "
                     "encoder are both reversed: " +
                         swap_leads + ", and " + swap_enc
                   : "the wheel ran backwards: the motor is wired backwards: " + swap_leads;
  }
  return it;
}

CheckItem judge_adc(const std::string& board, int c, const proto::SelfTestReport& r,
                    const JudgeConfig& cfg) {
  static const char* const kNames[3] = {"light sensor left", "light sensor right", "ground sensor"};
  const auto mv = [](uint16_t counts) {
    return static_cast<uint16_t>((static_cast<uint32_t>(counts) * kAvccMv + 511u) / 1023u);
  };
  const uint16_t lo = mv(r.adc_min_counts[c]), hi = mv(r.adc_max_counts[c]);
  CheckItem it;
  it.item = kNames[c];
  it.measured =
      lo == hi ? std::to_string(lo) + " mV" : std::to_string(lo) + "-" + std::to_string(hi) + " mV";
  const std::string p = pin(board, kNames[c]);
  if (hi <= cfg.adc_floor_mv) {
    it.verdict = Verdict::Skip;
    it.hint =
        "reads 0 V: not fitted (the thesis robot has none); if one is, check its supply "
        "(5V / GND) and OUT on " +
        p;
  } else if (lo >= cfg.adc_ceiling_mv) {
    it.verdict = Verdict::Fail;
    it.hint = "stuck at the supply: check its GND and OUT on " + p;
  }
  return it;
}

const char* verdict_name(Verdict v) {
  return v == Verdict::Pass ? "PASS" : (v == Verdict::Fail ? "FAIL" : "SKIP");
}

}  // namespace

std::string header_pin(const std::string& board, const std::string& key) {
  for (const BoardPins& b : kBoardPins) {
    if (board != b.board) continue;
    for (int i = 0; i < b.count; ++i) {
      if (key == b.pins[i].key) return b.pins[i].header;
    }
  }
  return "";
}

std::vector<CheckItem> judge_self_test(const proto::Hello& hello,
                                       const proto::SelfTestReport& report,
                                       const CheckEvidence& seen, const JudgeConfig& cfg) {
  const std::string board = board_of(hello);
  std::vector<CheckItem> out;
  const int n = std::min<int>(report.count, proto::SelfTestReport::kMaxSonars);
  const bool swept = hello.sonar_count == 1 && n == 1;
  for (int i = 0; i < n; ++i) {
    const size_t k = static_cast<size_t>(i);
    const int later = k < seen.echoes_seen.size() ? seen.echoes_seen[k] : 0;
    out.push_back(judge_sonar(board, i, report.sonars[i], later, swept, cfg));
  }
  if (n < hello.sonar_count) {
    CheckItem it;
    it.item = "sonars";
    it.verdict = Verdict::Fail;
    it.measured =
        std::to_string(n) + " reported of the " + std::to_string(hello.sonar_count) + " in Hello";
    it.hint = "firmware inconsistent: rebuild and flash it";
    out.push_back(it);
  }
  for (int w = 0; w < 2; ++w) out.push_back(judge_wheel(board, w, report, seen.run[w], cfg));
  for (int c = 0; c < 3; ++c) out.push_back(judge_adc(board, c, report, cfg));
  return out;
}

std::string format_check_table(const std::vector<CheckItem>& items) {
  size_t wi = 4, wm = 8;
  for (const CheckItem& it : items) {
    wi = std::max(wi, it.item.size());
    wm = std::max(wm, it.measured.size());
  }
  auto pad = [](std::string s, size_t w) {
    s.resize(std::max(s.size(), w), ' ');
    return s;
  };
  std::string out = pad("item", wi) + "  result  " + pad("measured", wm) + "  hint\n";
  int fails = 0, skips = 0;
  for (const CheckItem& it : items) {
    fails += it.verdict == Verdict::Fail;
    skips += it.verdict == Verdict::Skip;
    std::string line = pad(it.item, wi) + "  " + pad(verdict_name(it.verdict), 6) + "  " +
                       pad(it.measured, wm) + "  " + it.hint;
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out += line + "\n";
  }
  out += std::to_string(items.size()) +
         " items: " + std::to_string(static_cast<int>(items.size()) - fails - skips) + " PASS, " +
         std::to_string(fails) + " FAIL, " + std::to_string(skips) + " SKIP\n";
  return out;
}

// ------------------------------------------------------------------ CheckSession

CheckSession::CheckSession(const CheckConfig& cfg, std::function<void(const std::string&)> log)
    : cfg_(cfg), log_(std::move(log)), session_(link::SessionConfig{}, log_) {}

void CheckSession::on_bytes(const uint8_t* data, size_t n, double now_s) {
  if (start_s_ < 0.0) start_s_ = now_s;
  now_s_ = now_s;
  session_.on_bytes(data, n, now_s, *this);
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
    end(CheckStatus::Timeout, "no Hello from the board in " + fmt("%.0f s", cfg_.link_timeout_s) +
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
    end(CheckStatus::Timeout, "no self-test report " + fmt("%.0f s", cfg_.test_timeout_s) +
                                  " after the board took the command");
  }
  if (have_report_ && now_s - report_s_ >= cfg_.still_after_s) finish_judged();
  session_.flush(tx);
}

void CheckSession::on_hello(const proto::Hello& h, double /*now_s*/) {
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
  if (a.result != static_cast<uint8_t>(Status::Ok)) {
    end(CheckStatus::NoSelfTest,
        "the firmware refused the self-test: this image has none (on the Uno, flash the check "
        "image: cmake --build --preset avr-uno --target flash-check; flash handymap-fw again "
        "afterwards to map)");
    return;
  }
  mode_acked_s_ = mode_sent_s_;
}

void CheckSession::on_telemetry(const proto::Telemetry& t, double /*now_s*/) {
  if (mode_acked_s_ < 0.0) return;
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
  mounts_ = link::sonar_mounts(m, 0.2);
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
    if (r.index >= by_index.size()) continue;
    if (static_cast<int32_t>(r.time_ms - from_ms) < 0 ||
        static_cast<int32_t>(to_ms - r.time_ms) < 0)
      continue;
    by_index[r.index].push_back(r.range_m);
  }
  RangeProfile p(mounts_.size());
  for (size_t i = 0; i < by_index.size(); ++i) p[i] = median_range(by_index[i]);
  return p;
}

void CheckSession::finish_judged() {
  // The wheel runs from the Telemetry's duties: [left on .. left off], [right on .. right off].
  // Still windows: before the left run, between the runs (after the coasting), after the right.
  constexpr uint32_t kCoastMs = 150, kStillMs = 1500;
  uint32_t last_still = 0, l_on = 0, l_off = 0, r_on = 0, r_off = 0;
  uint16_t h_before = 0, h_mid = 0, h_after = 0;  // the firmware's heading in each still window
  int stage = 0;
  for (const MotorSample& m : motors_) {
    if (stage == 0 && m.left != 0 && m.right == 0) {
      l_on = m.time_ms;
      stage = 1;
    } else if (stage == 0) {
      last_still = m.time_ms;
      h_before = m.heading_bam;
    } else if (stage == 1 && m.left == 0) {
      l_off = m.time_ms;
      stage = 2;
    } else if (stage == 2 && m.right == 0 && m.left == 0) {
      h_mid = m.heading_bam;
    } else if (stage == 2 && m.right != 0) {
      r_on = m.time_ms;
      stage = 3;
    } else if (stage == 3 && m.right == 0) {
      r_off = m.time_ms;
      stage = 4;
    } else if (stage == 4) {
      h_after = m.heading_bam;
    }
  }
  if (stage == 4 && !mounts_.empty()) {
    const RangeProfile before = profile(l_on - kStillMs, last_still);
    uint32_t mid_end = r_on;
    for (const MotorSample& m : motors_) {
      if (m.time_ms < r_on && m.left == 0 && m.right == 0) mid_end = m.time_ms;
    }
    const RangeProfile mid = profile(l_off + kCoastMs, mid_end);
    const RangeProfile after = profile(r_off + kCoastMs, r_off + kCoastMs + kStillMs);
    // The size of each turn as the encoders have it (its sign may be wrong: that is the question).
    const auto turn = [](uint16_t from, uint16_t to) {
      return std::fabs(geo::rad_of_bam(static_cast<uint16_t>(to - from)));
    };
    evidence_.run[0] = estimate_rotation(mounts_, before, mid, turn(h_before, h_mid));
    evidence_.run[1] = estimate_rotation(mounts_, mid, after, turn(h_mid, h_after));
  }
  // Echoes per physical sonar: a swept sonar's readings are indexed by servo step.
  const proto::Hello& h = session_.hello();
  const bool swept = h.sonar_count == 1 && mounts_.size() > 1;
  evidence_.echoes_seen.assign(std::max<size_t>(h.sonar_count, 1), 0);
  for (const Reading& r : readings_) {
    const size_t sensor = swept ? 0 : r.index;
    if (sensor < evidence_.echoes_seen.size()) ++evidence_.echoes_seen[sensor];
  }
  items_ = judge_self_test(h, report_, evidence_);
  status_ = CheckStatus::Done;
}

}  // namespace hm::check
