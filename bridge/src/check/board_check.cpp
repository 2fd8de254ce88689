#include "hm/bridge/check/board_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "hm/bridge/check/board_pins_gen.hpp"
#include "hm/bridge/geometry/geometry.hpp"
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
  } else if (s.echoes == 0 && echoes_seen >= cfg.min_echoes_seen) {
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
  } else if (!quad && !turn.known) {
    // A single-channel encoder counts up either way: only the sonars could have told.
    it.hint =
        "its direction is not verified (the sonars saw no clear turn): if the wheel turned "
        "backwards, " +
        swap_leads;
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

}  // namespace hm::check
