/// @file
/// `handymap-bridge --check`: the board's self-test asked for, watched and judged.
///
/// CheckSession (no clock, no I/O: bytes and the caller's time in, bytes out) links to the
/// firmware, sends Mode SelfTest and follows the test through Telemetry (which wheel runs when)
/// and SonarScan (the still ranges before, between and after the wheel runs), until the
/// firmware's SelfTestReport arrives. judge_self_test() turns the report into one PASS / FAIL /
/// SKIP line per item, each FAIL with a hint that names the pins to check on that board (the pin
/// table comes from mcu/boards/*/pins.hpp through tools/wiring-guide --hints, at build time).
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hm/bridge/check/ring_rotation.hpp"
#include "hm/bridge/link/link_session.hpp"
#include "hm/proto/messages.hpp"

namespace hm::check {

enum class Verdict { Pass, Fail, Skip };

/// One line of the check's table.
struct CheckItem {
  std::string item;  ///< "sonar 3", "left wheel", "light sensor left", ...
  Verdict verdict = Verdict::Pass;
  std::string measured;  ///< what the board reported, e.g. "20 of 20 pings echoed, 812-845 mm"
  std::string hint;      ///< what to check (FAIL and SKIP lines), naming pins
};

/// Header pin of wire @p key ("sonar 3 echo", "encoder left A", "motor left PWM", "motor left
/// direction", "light sensor left", "ground sensor") on board @p board (Hello::board_name), e.g.
/// "D50"; "" when the board or the wire is not in the table.
std::string header_pin(const std::string& board, const std::string& key);

/// What the bridge saw itself during the test, beside the firmware's report.
struct CheckEvidence {
  /// Rotation seen by the sonars during each wheel's run ([0] left, [1] right); unknown when the
  /// profiles could not tell.
  RotationEstimate run[2];
  /// Echoes per physical sonar in the SonarScans of the whole test, the wheel runs included (a
  /// sonar that looked at nothing in range while still may echo once the robot has turned).
  std::vector<int> echoes_seen;
};

/// Judgement thresholds.
struct JudgeConfig {
  int min_counts = 8;  ///< a driven wheel must count at least this many (1/6 turn at 48)
  double min_echo_fraction = 0.25;  ///< fewer echoes than this share of the pings: intermittent
  int min_echoes_seen = 3;     ///< a sonar silent while still passes with this many echoes later
  uint16_t adc_floor_mv = 50;  ///< an analog input never above this reads "not connected"
  uint16_t adc_ceiling_mv = 4950;  ///< ... never below this: stuck at the supply
};

/// The check's lines for @p report from board @p hello (sonars, then wheels, then the analog
/// inputs), with the bridge's own @p seen: the rotations tell a reversed motor from a reversed
/// encoder, the echoes of the whole test a dead sonar from one that faced nothing in range.
std::vector<CheckItem> judge_self_test(const proto::Hello& hello,
                                       const proto::SelfTestReport& report,
                                       const CheckEvidence& seen, const JudgeConfig& cfg = {});

/// The lines as an aligned text table (item, result, measured, hint), ending with a summary line.
std::string format_check_table(const std::vector<CheckItem>& items);

/// How a check ended.
enum class CheckStatus {
  Running,
  Done,        ///< the report arrived and was judged (items() holds the lines)
  NoSelfTest,  ///< the firmware refused Mode SelfTest (its image has none)
  Refused,     ///< the bridge refused the firmware's Hello (another protocol or catalogue)
  BoardReset,  ///< the board reset during the test (a new Hello): brown-out when the motors start?
  Timeout,     ///< no Hello, or no report within the time limit
};

/// Timing of the check (caller's clock, s).
struct CheckConfig {
  double link_timeout_s = 10.0;  ///< give up when no Hello arrived by then
  double test_timeout_s = 30.0;  ///< ... when the report has not arrived this long after the Mode
  double mode_resend_s = 1.0;    ///< resend Mode SelfTest until it is acknowledged
  /// After the report, the still sonars are read until the firmware's clock (Telemetry) has passed
  /// the end of the last still window, or this long on the bridge's clock at most.
  double still_after_max_s = 4.0;
};

/// The check against one board over one link.
class CheckSession : public link::LinkHandler {
 public:
  /// @p log: progress lines (may be empty).
  CheckSession(const CheckConfig& cfg, std::function<void(const std::string&)> log);

  /// Feeds bytes received at @p now_s.
  void on_bytes(const uint8_t* data, size_t n, double now_s);
  /// The transport was (re)opened at @p now_s.
  void on_transport_reopened(double now_s);
  /// Advances timers at @p now_s and appends what is to be sent to @p tx.
  void poll(double now_s, std::vector<uint8_t>& tx);

  CheckStatus status() const { return status_; }
  /// Why it ended, for the statuses other than Running and Done.
  const std::string& failure() const { return failure_; }
  /// The judged lines (Done only).
  const std::vector<CheckItem>& items() const { return items_; }
  /// The firmware's Hello (zeroes before it).
  const proto::Hello& hello() const { return session_.hello(); }
  /// What the bridge saw during the test (Done only).
  const CheckEvidence& evidence() const { return evidence_; }

  // LinkHandler
  void on_hello(const proto::Hello& h, double now_s) override;
  void on_telemetry(const proto::Telemetry& t, double now_s) override;
  void on_scan(const proto::SonarScan& s) override;
  void on_strip(const proto::GridStrip& s) override;
  void on_delta(const proto::GridDelta&) override {}
  void on_ack(const proto::Ack& a) override;
  void on_status_log(const proto::StatusLog&) override {}
  void on_sonar_mounts(const proto::SonarMounts& m) override;
  void on_pong(uint32_t, double, double) override {}
  void on_self_test(const proto::SelfTestReport& r) override;

 private:
  struct Reading {
    uint32_t time_ms;
    uint8_t index;
    double range_m;
  };
  struct MotorSample {
    uint32_t time_ms;
    int16_t left_permille, right_permille;  // the commanded duties
    uint16_t heading_bam;                   // the firmware's odometry heading (from the encoders)
  };
  void finish_judged();
  /// Firmware time at which the last still window (after the right wheel's run) ends, once the
  /// Telemetry shows both runs over; 0 before.
  uint32_t still_end_ms() const;
  RangeProfile profile(uint32_t from_ms, uint32_t to_ms) const;
  void end(CheckStatus s, const std::string& why);

  CheckConfig cfg_;
  std::function<void(const std::string&)> log_;
  link::LinkSession session_;
  CheckStatus status_ = CheckStatus::Running;
  std::string failure_;
  std::vector<CheckItem> items_;
  CheckEvidence evidence_;
  double start_s_ = -1.0;
  double now_s_ = 0.0;  // time of the bytes being handled
  double mode_sent_s_ = -1.0;
  double mode_acked_s_ = -1.0;
  double report_s_ = -1.0;
  bool have_report_ = false;
  proto::SelfTestReport report_{};
  std::vector<mapping::SonarMount> mounts_;
  std::vector<Reading> readings_;
  std::vector<MotorSample> motors_;
  int phase_logged_ = 0;
  bool reopened_ = false;           // the next Hello answers our HelloRequest after a reopen
  uint32_t last_telemetry_ms_ = 0;  // firmware clock of the newest Telemetry
};

}  // namespace hm::check
