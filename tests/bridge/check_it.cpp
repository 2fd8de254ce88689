// handymap-bridge --check's parts: the pin table from the boards' pin maps, the sonar-seen turn,
// the judgement of a self-test report, and the whole CheckSession against the real firmware app
// on the simulated HAL (a robot "on a stand": the wheels turn, the room does not).
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "check_rig.hpp"
#include "hm/app/app.hpp"
#include "hm/bridge/check/board_check.hpp"
#include "hm/bridge/check/ring_rotation.hpp"
#include "hm/bridge/geometry/geometry.hpp"
#include "hm/proto/frame.hpp"
#include "hm/sim/sim_board.hpp"
#include "hm/status.hpp"

namespace hm::check {
namespace {

// ------------------------------------------------------------------ pins

TEST(CheckPins, HeaderPinsComeFromTheBoardsPinMaps) {
  EXPECT_EQ(header_pin("mega2560", "sonar 3 echo"), "D50");
  EXPECT_EQ(header_pin("mega2560", "sonar 3 trigger"), "D25");
  EXPECT_EQ(header_pin("mega2560", "encoder left A"), "D21");
  EXPECT_EQ(header_pin("mega2560", "motor right direction"), "D31");
  EXPECT_EQ(header_pin("mega2560", "ground sensor"), "A2");
  EXPECT_FALSE(header_pin("uno", "sonar 0 echo").empty());
  EXPECT_EQ(header_pin("uno", "sonar 7 echo"), "");
  EXPECT_EQ(header_pin("teensy", "sonar 0 echo"), "");
}

// ------------------------------------------------------------------ the turn

std::vector<mapping::SonarMount> ring8() {
  std::vector<mapping::SonarMount> m(8);
  for (int i = 0; i < 8; ++i) {
    const double b = i * geo::kPi / 4.0;
    m[static_cast<size_t>(i)] = {0.09 * std::cos(b), 0.09 * std::sin(b), b, 0.2};
  }
  return m;
}

/// Ranges of the ring on a robot at pose (x, y, th) in the box [0, w] x [0, h].
RangeProfile box_profile(const std::vector<mapping::SonarMount>& mounts, double w, double h,
                         double x, double y, double th) {
  RangeProfile p;
  for (const auto& m : mounts) {
    const double ox = x + m.x_m * std::cos(th) - m.y_m * std::sin(th);
    const double oy = y + m.x_m * std::sin(th) + m.y_m * std::cos(th);
    const double dx = std::cos(th + m.theta_rad), dy = std::sin(th + m.theta_rad);
    double t = 1e9;
    if (dx > 1e-9) t = std::min(t, (w - ox) / dx);
    if (dx < -1e-9) t = std::min(t, -ox / dx);
    if (dy > 1e-9) t = std::min(t, (h - oy) / dy);
    if (dy < -1e-9) t = std::min(t, -oy / dy);
    p.push_back(t <= 4.0 ? std::optional<double>(t) : std::nullopt);
  }
  return p;
}

/// The robot pivots by yaw about the wheel at (0, pivot_y) of its frame.
void pivot(double yaw, double pivot_y, double* x, double* y, double* th) {
  const double px = *x - pivot_y * std::sin(*th), py = *y + pivot_y * std::cos(*th);
  const double rx = *x - px, ry = *y - py;
  *x = px + rx * std::cos(yaw) - ry * std::sin(yaw);
  *y = py + rx * std::sin(yaw) + ry * std::cos(yaw);
  *th += yaw;
}

TEST(CheckRotation, TheSonarsTellClockwiseFromCounterClockwise) {
  const auto mounts = ring8();
  for (const double yaw_deg : {-45.0, -30.0, 30.0, 45.0}) {
    for (const double track : {0.12, 0.15, 0.2}) {
      double x = 1.3, y = 1.1, th = 0.3;
      const RangeProfile before = box_profile(mounts, 3.5, 2.6, x, y, th);
      // The left wheel forward turns clockwise about the right wheel, and so on.
      pivot(yaw_deg * geo::kDegToRad, yaw_deg < 0 ? -track / 2 : track / 2, &x, &y, &th);
      const RangeProfile after = box_profile(mounts, 3.5, 2.6, x, y, th);
      // The encoders' size of the turn is off (wrong wheel base in the firmware): +30 %.
      const RotationEstimate r =
          estimate_rotation(mounts, before, after, std::fabs(yaw_deg) * 1.3 * geo::kDegToRad);
      EXPECT_TRUE(r.known) << yaw_deg << " deg, track " << track;
      EXPECT_GT(r.yaw_rad * yaw_deg, 0.0) << yaw_deg << " deg, track " << track;
    }
  }
}

TEST(CheckRotation, NoTurnOrTooFewEchoesIsNotKnown) {
  const auto mounts = ring8();
  // On a stand: the wheels turned, the robot did not.
  const RangeProfile still = box_profile(mounts, 3.5, 2.6, 1.3, 1.1, 0.3);
  EXPECT_FALSE(estimate_rotation(mounts, still, still, 40.0 * geo::kDegToRad).known);
  // Too few echoes to draw an outline.
  RangeProfile sparse(8);
  sparse[0] = 1.0;
  sparse[4] = 1.0;
  EXPECT_FALSE(estimate_rotation(mounts, sparse, sparse).known);
}

// ------------------------------------------------------------------ the judgement

proto::Hello mega_hello() {
  proto::Hello h{};
  std::snprintf(h.board_name, sizeof(h.board_name), "mega2560");
  h.sonar_count = 8;
  return h;
}

proto::SelfTestReport good_report() {
  proto::SelfTestReport r{};
  r.flags = proto::kSelfTestQuadrature;
  r.count = 8;
  for (auto& s : r.sonars) s = {20, 20, 900, 950};
  r.run_counts[0][0] = 58;
  r.run_counts[1][1] = 57;
  return r;
}

CheckEvidence turned(double left_yaw, double right_yaw) {
  CheckEvidence e;
  e.run[0].known = left_yaw != 0.0;
  e.run[0].yaw_rad = left_yaw;
  e.run[1].known = right_yaw != 0.0;
  e.run[1].yaw_rad = right_yaw;
  e.echoes_seen.assign(8, 30);
  return e;
}

TEST(CheckJudge, AGoodBoardPassesEveryItem) {
  const auto items = judge_self_test(mega_hello(), good_report(), turned(-0.7, 0.7));
  ASSERT_EQ(items.size(), 8u + 2u + 3u);
  for (const auto& it : items) {
    if (it.item.rfind("light", 0) == 0 || it.item.rfind("ground", 0) == 0) {
      EXPECT_EQ(it.verdict, Verdict::Skip) << it.item;  // reads 0 V: not fitted
    } else {
      EXPECT_EQ(it.verdict, Verdict::Pass) << it.item << ": " << it.hint;
    }
  }
  const std::string table = format_check_table(items);
  EXPECT_NE(table.find("13 items: 10 PASS, 0 FAIL, 3 SKIP"), std::string::npos) << table;
}

TEST(CheckJudge, ADeadSonarIsNamedWithItsPins) {
  proto::SelfTestReport r = good_report();
  r.sonars[3] = {20, 0, 0, 0};
  r.sonars[5] = {20, 0, 0, 0};  // faced nothing in range, echoed once the robot had turned
  CheckEvidence e = turned(-0.7, 0.7);
  e.echoes_seen[3] = 0;
  e.echoes_seen[5] = 6;
  const auto items = judge_self_test(mega_hello(), r, e);
  EXPECT_EQ(item(items, "sonar 3").verdict, Verdict::Fail);
  EXPECT_NE(
      item(items, "sonar 3").hint.find("no echo in 20 pings: check ECHO on D50 and TRIG on D25"),
      std::string::npos)
      << item(items, "sonar 3").hint;
  EXPECT_EQ(item(items, "sonar 5").verdict, Verdict::Pass);
  r.sonars[3] = {20, 3, 900, 950};  // 3 of 20: intermittent
  e.echoes_seen[3] = 3;
  EXPECT_EQ(item(judge_self_test(mega_hello(), r, e), "sonar 3").verdict, Verdict::Fail);
}

TEST(CheckJudge, TheTurnTellsAReversedEncoderFromAReversedMotor) {
  proto::SelfTestReport r = good_report();
  r.run_counts[0][0] = -58;  // left counted backwards ...
  r.run_counts[1][1] = -57;  // right counted backwards ...
  // ... the left wheel ran forwards (clockwise turn), the right ran backwards (clockwise too).
  auto items = judge_self_test(mega_hello(), r, turned(-0.7, -0.7));
  const CheckItem& l = item(items, "left wheel");
  const CheckItem& rt = item(items, "right wheel");
  EXPECT_EQ(l.verdict, Verdict::Fail);
  EXPECT_NE(l.hint.find("swap encoder left A and B (D21, D20)"), std::string::npos) << l.hint;
  EXPECT_EQ(rt.verdict, Verdict::Fail);
  EXPECT_NE(rt.hint.find("the motor is wired backwards"), std::string::npos) << rt.hint;
  EXPECT_NE(rt.hint.find("D31"), std::string::npos) << rt.hint;
  // Without a seen turn (a robot on a stand) both causes are named.
  items = judge_self_test(mega_hello(), r, turned(0.0, 0.0));
  EXPECT_NE(item(items, "left wheel").hint.find("if the wheel turned backwards"),
            std::string::npos);
  EXPECT_NE(item(items, "left wheel").hint.find("D21"), std::string::npos);
}

TEST(CheckJudge, SilentOrCrossedWheelsAndStuckSensors) {
  proto::SelfTestReport r = good_report();
  r.run_counts[0][0] = 0;   // the left run moved nothing
  r.run_counts[1][0] = 55;  // the right run moved the left encoder
  r.run_counts[1][1] = 0;
  r.adc_min_counts[2] = r.adc_max_counts[2] = 1020;  // ground sensor at the supply
  r.adc_min_counts[0] = 400;
  r.adc_max_counts[0] = 420;
  const auto items = judge_self_test(mega_hello(), r, turned(0.0, 0.0));
  EXPECT_EQ(item(items, "left wheel").verdict, Verdict::Fail);
  EXPECT_NE(item(items, "left wheel").hint.find("no counts: check the motor (PWM on D6"),
            std::string::npos)
      << item(items, "left wheel").hint;
  EXPECT_NE(item(items, "right wheel").hint.find("swapped between the sides"), std::string::npos)
      << item(items, "right wheel").hint;
  EXPECT_EQ(item(items, "ground sensor").verdict, Verdict::Fail);
  EXPECT_NE(item(items, "ground sensor").hint.find("A2"), std::string::npos);
  EXPECT_EQ(item(items, "light sensor left").verdict, Verdict::Pass);
  EXPECT_EQ(item(items, "light sensor left").measured, "1955-2053 mV");
}

TEST(CheckJudge, ASingleChannelEncoderLeavesTheDirectionToTheSonars) {
  proto::SelfTestReport r = good_report();
  r.flags = 0;  // single channel: counts are always forward
  // The left wheel turned the robot counter-clockwise: it ran backwards.
  const auto items = judge_self_test(mega_hello(), r, turned(0.7, 0.7));
  EXPECT_EQ(item(items, "left wheel").verdict, Verdict::Fail);
  EXPECT_NE(item(items, "left wheel").hint.find("motor is wired backwards"), std::string::npos);
  EXPECT_EQ(item(items, "right wheel").verdict, Verdict::Pass);
  // With no turn seen, the wheel passes but says its direction was not verified.
  const auto unseen = judge_self_test(mega_hello(), r, turned(0.0, 0.0));
  EXPECT_EQ(item(unseen, "left wheel").verdict, Verdict::Pass);
  EXPECT_NE(item(unseen, "left wheel").hint.find("direction is not verified"), std::string::npos);
}

// ------------------------------------------------------------------ the session, end to end

TEST(CheckSession, AGoodBoardOnAStandPasses) {
  StandRig rig(0, false);
  rig.run(40.0);
  ASSERT_EQ(rig.check.status(), CheckStatus::Done) << rig.check.failure();
  const auto& items = rig.check.items();
  for (int i = 0; i < 8; ++i)
    EXPECT_EQ(item(items, "sonar " + std::to_string(i)).verdict, Verdict::Pass) << i;
  EXPECT_EQ(item(items, "left wheel").verdict, Verdict::Pass) << item(items, "left wheel").hint;
  EXPECT_EQ(item(items, "right wheel").verdict, Verdict::Pass);
  EXPECT_FALSE(rig.check.evidence().run[0].known);  // on a stand the room does not turn
  EXPECT_NE(item(items, "sonar 2").measured.find("1000-100"), std::string::npos)
      << item(items, "sonar 2").measured;
}

TEST(CheckSession, ADeadSonarAndABackwardsEncoderFail) {
  StandRig rig(1u << 2, true);
  rig.run(40.0);
  ASSERT_EQ(rig.check.status(), CheckStatus::Done) << rig.check.failure();
  const auto& items = rig.check.items();
  EXPECT_EQ(item(items, "sonar 2").verdict, Verdict::Fail);
  EXPECT_NE(item(items, "sonar 2").hint.find("D51"), std::string::npos);
  EXPECT_EQ(item(items, "left wheel").verdict, Verdict::Pass);
  EXPECT_EQ(item(items, "right wheel").verdict, Verdict::Fail);
  // On a stand the sonars see no turn: both causes are named, with the right wheel's pins.
  EXPECT_NE(
      item(items, "right wheel").hint.find("if the wheel turned backwards, swap the right motor"),
      std::string::npos)
      << item(items, "right wheel").hint;
  EXPECT_NE(item(items, "right wheel").hint.find("swap encoder right A and B (D19, D18)"),
            std::string::npos)
      << item(items, "right wheel").hint;
}

/// Feeds firmware message @p m (sequence @p seq) to @p check at @p now_s.
template <typename M>
void feed(CheckSession& check, const M& m, uint8_t seq, double now_s) {
  uint8_t buf[proto::kMaxWireFrameBytes];
  size_t n = 0;
  ASSERT_EQ(proto::encode_frame(m, seq, buf, sizeof(buf), &n), Status::Ok);
  check.on_bytes(buf, n, now_s);
}

TEST(CheckSession, AnImageWithoutTheSelfTestSaysWhichToFlash) {
  CheckSession check(CheckConfig{}, nullptr);
  std::vector<uint8_t> tx;
  check.poll(0.0, tx);
  proto::Hello h{};
  h.protocol_version = proto::kProtocolVersion;
  h.schema_hash = proto::kSchemaHash;
  std::snprintf(h.board_name, sizeof(h.board_name), "uno");
  h.sonar_count = 1;
  feed(check, h, 0, 0.1);
  tx.clear();
  check.poll(0.2, tx);  // sends Mode SelfTest
  EXPECT_FALSE(tx.empty());
  proto::Ack damaged{static_cast<uint8_t>(proto::MsgType::Mode), 0,
                     static_cast<uint8_t>(Status::BadLength)};
  feed(check, damaged, 1, 0.3);
  EXPECT_EQ(check.status(), CheckStatus::Running);  // another refusal: sent again
  tx.clear();
  check.poll(0.4, tx);
  EXPECT_FALSE(tx.empty());
  proto::Ack refused{static_cast<uint8_t>(proto::MsgType::Mode), 1,
                     static_cast<uint8_t>(Status::Invalid)};
  feed(check, refused, 2, 0.5);
  EXPECT_EQ(check.status(), CheckStatus::NoSelfTest);
  EXPECT_NE(check.failure().find("--target flash-check"), std::string::npos) << check.failure();
}

TEST(CheckSession, NoBoardTimesOut) {
  CheckConfig cfg;
  cfg.link_timeout_s = 2.0;
  CheckSession check(cfg, nullptr);
  std::vector<uint8_t> tx;
  for (double t = 0.0; t < 3.0 && check.status() == CheckStatus::Running; t += 0.01)
    check.poll(t, tx);
  EXPECT_EQ(check.status(), CheckStatus::Timeout);
  EXPECT_NE(check.failure().find("no Hello"), std::string::npos) << check.failure();
  EXPECT_FALSE(tx.empty());  // it asked (HelloRequest)
}

}  // namespace
}  // namespace hm::check
