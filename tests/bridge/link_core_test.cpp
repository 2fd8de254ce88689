// BridgeCore against a scripted firmware: handshake, resync, board reset, strips, pose
// corrections, sonar integration. Expected values are hand-computed from the protocol spec.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "hm/bridge/link/bridge_core.hpp"
#include "hm/bridge/link/transport.hpp"
#include "link_test_util.hpp"

namespace hm::link {
namespace {

using testing::FakeFirmware;
using testing::of_type;
using testing::parse_frames;
using testing::RxFrame;

BridgeConfig quiet_config(const std::string& explore = "none") {
  BridgeConfig c;
  c.explore = explore;
  c.stats_log_period_s = 0.0;
  return c;
}

struct Harness {
  explicit Harness(BridgeConfig cfg = quiet_config()) : core(std::move(cfg)) {}
  void feed(const std::vector<uint8_t>& bytes, double now_s) {
    core.on_bytes(bytes.data(), bytes.size(), now_s);
  }
  std::vector<RxFrame> poll(double now_s) {
    std::vector<uint8_t> tx;
    core.poll(now_s, tx);
    all_tx.insert(all_tx.end(), tx.begin(), tx.end());
    return parse_frames(tx);
  }
  BridgeCore core;
  FakeFirmware fw;
  std::vector<uint8_t> all_tx;
};

/// The firmware's Ack of a command frame the bridge sent (result Ok).
proto::Ack ack_of(const RxFrame& f) {
  proto::Ack a{};
  a.acked_type = static_cast<uint8_t>(f.type);
  a.acked_seq = f.seq;
  a.result = static_cast<uint8_t>(Status::Ok);
  return a;
}

bool is_command(const RxFrame& f) {
  return f.type == proto::MsgType::Goal || f.type == proto::MsgType::Waypoints ||
         f.type == proto::MsgType::Mode;
}

std::string hex8(uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof(b), "%08x", v);
  return b;
}

TEST(LinkCore, AcceptsMatchingHelloAndSendsModeAndPing) {
  Harness h;
  EXPECT_FALSE(h.core.linked());
  h.feed(h.fw.frame(FakeFirmware::hello()), 0.0);
  EXPECT_TRUE(h.core.linked());
  EXPECT_EQ(h.core.handshake_error(), "");
  const auto out = h.poll(0.0);
  const auto modes = of_type(out, proto::MsgType::Mode);
  ASSERT_EQ(modes.size(), 1u);
  EXPECT_EQ(modes[0].as<proto::Mode>().mode,
            static_cast<uint8_t>(proto::RobotMode::Explore));  // explore none
  EXPECT_EQ(of_type(out, proto::MsgType::Ping).size(), 1u);
  EXPECT_EQ(of_type(out, proto::MsgType::HelloRequest).size(), 0u);
}

TEST(LinkCore, ExplorerPutsFirmwareInGoalMode) {
  Harness h(quiet_config("frontier"));
  h.feed(h.fw.frame(FakeFirmware::hello()), 0.0);
  const auto modes = of_type(h.poll(0.0), proto::MsgType::Mode);
  ASSERT_EQ(modes.size(), 1u);
  EXPECT_EQ(modes[0].as<proto::Mode>().mode, static_cast<uint8_t>(proto::RobotMode::Goal));
}

TEST(LinkCore, ExplorerFinalHeadingGoesOutAsGoalWithHeading) {
  // Nothing sensed: the frontier explorer's first plans are sweeps in place, one waypoint (where
  // the robot stands) with a final heading, which the firmware only takes as a Goal.
  Harness h(quiet_config("frontier"));
  h.feed(h.fw.frame(FakeFirmware::hello()), 0.0);
  h.feed(h.fw.frame(FakeFirmware::ring()), 0.0);
  for (const RxFrame& f : h.poll(0.0)) {
    if (is_command(f)) h.feed(h.fw.frame(ack_of(f)), 0.0);
  }
  std::vector<RxFrame> goals;
  std::vector<RxFrame> waypoints;
  for (int i = 1; i <= 60; ++i) {
    const double t = 0.1 * i;
    h.feed(h.fw.frame(FakeFirmware::telemetry(uint32_t(100 * i), 1000, 500, 0)), t);
    for (const RxFrame& f : h.poll(t)) {
      if (f.type == proto::MsgType::Goal) goals.push_back(f);
      if (f.type == proto::MsgType::Waypoints) waypoints.push_back(f);
      if (is_command(f)) h.feed(h.fw.frame(ack_of(f)), t);
    }
  }
  EXPECT_EQ(h.core.stats().commands_resent, 0u);  // every command was Acked
  ASSERT_GE(h.core.stats().plans, 2u);
  ASSERT_FALSE(goals.empty());
  for (const RxFrame& w : waypoints) {
    EXPECT_EQ(w.as<proto::Waypoints>().count, 0u);  // only the stop once exploration is done
  }
  const proto::Goal g = goals[0].as<proto::Goal>();
  EXPECT_EQ(g.flags & proto::kGoalHasHeading, proto::kGoalHasHeading);
  EXPECT_NEAR(g.x_mm, 1000, 1);
  EXPECT_NEAR(g.y_mm, 500, 1);
  EXPECT_NE(g.heading_bam, 0);  // a turn, not the current heading
  // The same sweep is not re-sent every plan (that would restart the turn).
  EXPECT_LT(goals.size(), size_t(h.core.stats().plans));
  EXPECT_TRUE(h.core.report_json().contains("exploration"));
}

TEST(LinkCore, NoPlanBeforeTheSonarMountsAreKnown) {
  // The SonarMounts after the Hello lost on the link: every scan is dropped until it comes, so
  // the explorer must not plan (its sweeps would look at an empty map and end in "done").
  Harness h(quiet_config("frontier"));
  h.feed(h.fw.frame(FakeFirmware::hello()), 0.0);
  auto run = [&](int from, int to) {
    for (int i = from; i <= to; ++i) {
      const double t = 0.1 * i;
      h.feed(h.fw.frame(FakeFirmware::telemetry(uint32_t(100 * i), 1000, 500, 0)), t);
      for (const RxFrame& f : h.poll(t)) {
        if (is_command(f)) h.feed(h.fw.frame(ack_of(f)), t);
      }
    }
  };
  run(1, 60);
  EXPECT_EQ(h.core.stats().plans, 0u) << "planned without sonar mounts";
  EXPECT_FALSE(h.core.exploration_done());
  h.feed(h.fw.frame(FakeFirmware::ring()), 6.05);
  run(61, 120);
  EXPECT_GE(h.core.stats().plans, 1u) << "no plan once the mounts arrived";
}

TEST(LinkCore, UnackedCommandIsSentAgain) {
  // A Mode or path lost on the link (no Ack) goes out again after command_retry_s, and only the
  // unacked one; an Ack stops the retries.
  BridgeConfig cfg = quiet_config("frontier");
  cfg.command_retry_s = 0.5;
  Harness h(cfg);
  h.feed(h.fw.frame(FakeFirmware::hello()), 0.0);
  std::vector<RxFrame> modes = of_type(h.poll(0.0), proto::MsgType::Mode);
  ASSERT_EQ(modes.size(), 1u);
  EXPECT_TRUE(of_type(h.poll(0.3), proto::MsgType::Mode).empty());  // not yet
  modes = of_type(h.poll(0.6), proto::MsgType::Mode);
  ASSERT_EQ(modes.size(), 1u);  // resent
  EXPECT_EQ(modes[0].as<proto::Mode>().mode, static_cast<uint8_t>(proto::RobotMode::Goal));
  EXPECT_EQ(h.core.stats().commands_resent, 1u);
  h.feed(h.fw.frame(ack_of(modes[0])), 0.6);
  EXPECT_TRUE(of_type(h.poll(1.2), proto::MsgType::Mode).empty());
  EXPECT_TRUE(of_type(h.poll(2.0), proto::MsgType::Mode).empty());
  EXPECT_EQ(h.core.stats().commands_resent, 1u);
}

TEST(LinkCore, RefusesOtherProtocolVersionByName) {
  Harness h;
  const auto req = of_type(h.poll(0.0), proto::MsgType::HelloRequest);
  ASSERT_EQ(req.size(), 1u);  // asks for a Hello while unlinked
  h.feed(h.fw.frame(FakeFirmware::hello(proto::kProtocolVersion + 1)), 0.1);
  EXPECT_FALSE(h.core.linked());
  EXPECT_EQ(h.core.handshake_error(),
            "firmware refused: protocol version " + std::to_string(proto::kProtocolVersion + 1) +
                " differs from the bridge's " + std::to_string(proto::kProtocolVersion));
  // Commands are not sent and firmware data is ignored while refused.
  h.feed(h.fw.frame(FakeFirmware::telemetry(100, 0, 0, 0)), 0.2);
  EXPECT_EQ(h.core.stats().telemetry, 0u);
  EXPECT_EQ(h.core.stats().frames_ignored, 1u);
  const auto out = h.poll(0.3);
  EXPECT_EQ(of_type(out, proto::MsgType::Mode).size(), 0u);
  EXPECT_EQ(of_type(out, proto::MsgType::Ping).size(), 0u);
  // Keeps refusing (and asking) until a matching Hello arrives.
  EXPECT_EQ(of_type(h.poll(2.5), proto::MsgType::HelloRequest).size(), 1u);
  h.feed(h.fw.frame(FakeFirmware::hello(proto::kProtocolVersion + 1)), 2.6);
  EXPECT_FALSE(h.core.linked());
  EXPECT_EQ(h.core.stats().handshake_refusals, 2u);
  h.feed(h.fw.frame(FakeFirmware::hello()), 2.7);
  EXPECT_TRUE(h.core.linked());
  EXPECT_EQ(h.core.handshake_error(), "");
}

TEST(LinkCore, RefusesOtherSchemaHashByName) {
  Harness h;
  const uint32_t other = proto::kSchemaHash ^ 0x00010000u;
  h.feed(h.fw.frame(FakeFirmware::hello(proto::kProtocolVersion, other)), 0.0);
  EXPECT_FALSE(h.core.linked());
  EXPECT_EQ(h.core.handshake_error(), "firmware refused: schema hash 0x" + hex8(other) +
                                          " differs from the bridge's 0x" +
                                          hex8(proto::kSchemaHash));
  EXPECT_EQ(handshake_refusal(proto::kProtocolVersion, 0xdeadbeefu),
            "firmware refused: schema hash 0xdeadbeef differs from the bridge's 0x" +
                hex8(proto::kSchemaHash));
  // A version mismatch is reported first (it explains the hash too).
  EXPECT_EQ(handshake_refusal(7, 0xdeadbeefu).rfind("firmware refused: protocol version 7", 0), 0u);
}

TEST(LinkCore, ResyncsAfterGarbage) {
  Harness h;
  // 01 02 03 00: a 3-byte COBS block that decodes to 2 bytes -> too short for a frame (1 resync).
  h.feed({0x01, 0x02, 0x03, 0x00}, 0.0);
  EXPECT_EQ(h.core.stats().resyncs, 1u);
  // A valid frame with one payload byte flipped -> CRC error (2nd resync), then frames accepted.
  std::vector<uint8_t> bad = h.fw.frame(FakeFirmware::hello());
  bad[6] ^= 0x40;
  h.feed(bad, 0.0);
  EXPECT_EQ(h.core.stats().crc_errors, 1u);
  EXPECT_EQ(h.core.stats().resyncs, 2u);
  EXPECT_FALSE(h.core.linked());
  // Random garbage without any delimiter, then a valid frame: the garbage and the frame merge
  // into one rejected block (3rd resync); the next frame is accepted.
  std::vector<uint8_t> junk;
  uint32_t x = 12345;
  for (int i = 0; i < 300; ++i) {
    x = x * 1103515245u + 12345u;
    junk.push_back(static_cast<uint8_t>(((x >> 16) % 255u) + 1u));  // 1..255, never 0
  }
  junk.push_back(0x00);
  h.feed(junk, 0.0);
  EXPECT_EQ(h.core.stats().resyncs, 3u);
  h.feed(h.fw.frame(FakeFirmware::hello()), 0.0);
  h.feed(h.fw.frame(FakeFirmware::telemetry(100, 0, 0, 0)), 0.1);
  EXPECT_TRUE(h.core.linked());
  EXPECT_EQ(h.core.stats().telemetry, 1u);
  EXPECT_EQ(h.core.stats().resyncs, 3u);
}

TEST(LinkCore, BoardResetKeepsMapAndReregistersPose) {
  BridgeConfig cfg = quiet_config();
  cfg.pose_correction_hz = 0.0;  // only the re-registration correction
  Harness h(cfg);
  h.feed(h.fw.frame(FakeFirmware::hello()), 0.0);
  for (int i = 1; i <= 10; ++i)
    h.feed(h.fw.frame(FakeFirmware::telemetry(100u * static_cast<uint32_t>(i), 100 * i, 0, 0)),
           0.1 * i);
  proto::GridStrip s{};
  s.strip_seq = 5;
  s.origin_x_cells = 30;
  s.origin_y_cells = -3;
  s.axis = static_cast<uint8_t>(proto::StripAxis::Column);
  s.length_cells = 3;
  s.cells_packed[0] = 0x72;  // cell 0 code 2, cell 1 code 7
  s.cells_packed[1] = 0x05;  // cell 2 code 5
  h.feed(h.fw.frame(s), 1.05);
  EXPECT_EQ(h.core.map().count_code(mapping::Cell{30, -2}), 7);
  h.poll(1.05);
  const mapping::Pose2 before = h.core.fused_pose();
  EXPECT_NEAR(before.x_m, 1.0, 1e-6);

  // Reset: new Hello with sequence 0, firmware clock restarted at its origin; a power-on, so its
  // strips are numbered from 0 under a new epoch.
  h.fw.reset();
  proto::Hello fresh = FakeFirmware::hello();
  fresh.strip_epoch = 1;
  fresh.reset_cause_flags = proto::kResetPowerOn;
  h.feed(h.fw.frame(fresh), 1.2);
  h.feed(h.fw.frame(FakeFirmware::telemetry(7, 0, 0, 0)), 1.21);
  EXPECT_EQ(h.core.stats().board_resets, 1u);
  EXPECT_EQ(h.core.map().count_code(mapping::Cell{30, -2}), 7);  // map kept
  EXPECT_NEAR(h.core.fused_pose().x_m, before.x_m, 1e-6);        // no jump to the new origin
  const auto out = h.poll(1.22);
  const auto corr = of_type(out, proto::MsgType::PoseCorrection);
  ASSERT_EQ(corr.size(), 1u);
  const auto c = corr[0].as<proto::PoseCorrection>();
  EXPECT_EQ(c.time_ms, 7u);
  EXPECT_EQ(c.x_mm, 1000);
  EXPECT_EQ(c.y_mm, 0);
  ASSERT_EQ(of_type(out, proto::MsgType::Mode).size(), 1u);  // state resent
  // The bridge asks the new boot how it numbers its strips; until its Hello says, a strip is
  // neither applied nor acked (the board sends it again).
  EXPECT_EQ(of_type(out, proto::MsgType::HelloRequest).size(), 1u);
  s.strip_seq = 0;
  s.origin_x_cells = 40;
  h.feed(h.fw.frame(s), 1.25);
  EXPECT_EQ(h.core.stats().strips_deferred, 1u);
  EXPECT_EQ(h.core.map().count_code(mapping::Cell{40, -1}), 0);
  EXPECT_TRUE(of_type(h.poll(1.26), proto::MsgType::StripAck).empty());
  h.feed(h.fw.frame(fresh), 1.28);  // the answer: numbering from 0
  EXPECT_EQ(h.core.stats().boots_restarting_strips, 1u);
  // The strip counter restarted: strip 0 of the new boot is new, not a duplicate.
  h.feed(h.fw.frame(s), 1.3);
  EXPECT_EQ(h.core.stats().strips_duplicate, 0u);
  EXPECT_EQ(h.core.map().count_code(mapping::Cell{40, -1}), 5);
  EXPECT_EQ(h.core.stats().strips_missing, 0u);
}

TEST(LinkCore, StripsLostRightAfterAResetAreCountedMissing) {
  // After a reset the firmware numbers its strips from 0 again: when the first strip the bridge
  // sees is 3, strips 0..2 of the new boot were lost and must be reported.
  Harness h;
  h.feed(h.fw.frame(FakeFirmware::hello()), 0.0);
  h.feed(h.fw.frame(FakeFirmware::telemetry(100, 0, 0, 0)), 0.1);
  h.fw.reset();
  proto::Hello fresh = FakeFirmware::hello();
  fresh.strip_epoch = 1;  // numbering from 0
  h.feed(h.fw.frame(fresh), 0.2);
  h.feed(h.fw.frame(FakeFirmware::telemetry(5, 0, 0, 0)), 0.21);
  ASSERT_EQ(h.core.stats().board_resets, 1u);
  h.feed(h.fw.frame(fresh), 0.25);  // answers the bridge's HelloRequest
  proto::GridStrip s{};
  s.strip_seq = 3;
  s.axis = static_cast<uint8_t>(proto::StripAxis::Column);
  s.length_cells = 1;
  s.cells_packed[0] = 0x02;
  h.feed(h.fw.frame(s), 0.3);
  EXPECT_EQ(h.core.stats().strips_missing, 3u);
  s.strip_seq = 1;  // a late resend fills one gap
  h.feed(h.fw.frame(s), 0.4);
  EXPECT_EQ(h.core.stats().strips_missing, 2u);
}

/// Feeds one-cell column strips numbered first..last, 10 ms apart from t0_s.
void feed_strips(Harness& h, uint16_t first, uint16_t last, double t0_s) {
  proto::GridStrip s{};
  s.axis = static_cast<uint8_t>(proto::StripAxis::Column);
  s.length_cells = 1;
  s.cells_packed[0] = 0x02;
  for (uint16_t k = first; k <= last; ++k) {
    s.strip_seq = k;
    h.feed(h.fw.frame(s), t0_s + 0.01 * (k - first));
  }
}

TEST(LinkCore, ABootThatKeptItsStripsIsNotCountedMissingAndNoStripIsAppliedTwice) {
  // A watchdog reset with strips 4 and 5 unacked (5 never arrived): the new boot's Hello says its
  // numbering continues, it resends 4 and 5 and goes on with 6.
  Harness h;
  h.feed(h.fw.frame(FakeFirmware::hello()), 0.0);
  h.feed(h.fw.frame(FakeFirmware::telemetry(100, 0, 0, 0)), 0.1);
  feed_strips(h, 0, 4, 0.11);
  h.fw.reset();
  proto::Hello kept = FakeFirmware::hello();  // the same strip epoch as the boot before
  kept.reset_cause_flags = proto::kResetWatchdog;
  h.feed(h.fw.frame(kept), 0.2);
  h.feed(h.fw.frame(FakeFirmware::telemetry(5, 0, 0, 0)), 0.21);
  ASSERT_EQ(h.core.stats().board_resets, 1u);
  h.feed(h.fw.frame(kept), 0.25);  // answers the HelloRequest
  feed_strips(h, 4, 6, 0.3);
  EXPECT_EQ(h.core.stats().boots_continuing_strips, 1u);
  EXPECT_EQ(h.core.stats().strips_applied, 7u);  // 0..6, strip 4 once
  EXPECT_EQ(h.core.stats().strips_duplicate, 1u);
  EXPECT_EQ(h.core.stats().strips_missing, 0u);
}

TEST(LinkCore, ABootThatContinuesAnUnseenBootsNumberingIsNotTakenForTheOldOne) {
  // Boot 0 sends strips 0..4. Boot 1 (a power-on: numbers from 0 under epoch 1) dies before its
  // Hello reaches the bridge; boot 2 (a watchdog reset) keeps boot 1's queue and says epoch 1.
  // Its strips 0 and 1 are boot 1's, not boot 0's: new, applied, not duplicates.
  Harness h;
  h.feed(h.fw.frame(FakeFirmware::hello()), 0.0);
  h.feed(h.fw.frame(FakeFirmware::telemetry(100, 0, 0, 0)), 0.1);
  feed_strips(h, 0, 4, 0.11);
  h.fw.reset();  // boot 1: its Hello is lost
  h.feed(h.fw.frame(FakeFirmware::telemetry(50, 0, 0, 0)), 0.2);
  ASSERT_EQ(h.core.stats().board_resets, 1u);
  h.fw.reset();  // boot 2
  proto::Hello second = FakeFirmware::hello();
  second.strip_epoch = 1;
  second.reset_cause_flags = proto::kResetWatchdog;
  h.feed(h.fw.frame(second), 0.3);
  h.feed(h.fw.frame(FakeFirmware::telemetry(5, 0, 0, 0)), 0.31);
  h.feed(h.fw.frame(second), 0.35);  // answers the HelloRequest
  feed_strips(h, 0, 1, 0.4);
  EXPECT_GE(h.core.stats().boots_restarting_strips, 1u);  // boot 0's numbering was left
  EXPECT_EQ(h.core.stats().strips_applied, 7u);
  EXPECT_EQ(h.core.stats().strips_duplicate, 0u);
}

TEST(LinkCore, AcksEveryStripAndAppliesEachOnce) {
  Harness h;
  h.feed(h.fw.frame(FakeFirmware::hello()), 0.0);
  h.poll(0.0);
  proto::GridStrip s{};
  s.strip_seq = 0;
  s.origin_x_cells = -2;
  s.origin_y_cells = 4;
  s.axis = static_cast<uint8_t>(proto::StripAxis::Row);
  s.length_cells = 2;
  s.cells_packed[0] = 0x93;  // (-2,4) code 3, (-1,4) code 9
  h.feed(h.fw.frame(s), 0.1);
  auto acks = of_type(h.poll(0.1), proto::MsgType::StripAck);
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].as<proto::StripAck>().strip_seq, 0u);
  EXPECT_EQ(h.core.map().count_code(mapping::Cell{-2, 4}), 3);
  EXPECT_EQ(h.core.map().count_code(mapping::Cell{-1, 4}), 9);

  // The firmware resends strip 0 (our ack was lost) while the cells moved on: acked again, not
  // applied again.
  h.feed(h.fw.frame(FakeFirmware::telemetry(10, 0, 0, 0)), 0.15);
  proto::GridStrip later = s;
  later.cells_packed[0] = 0x11;
  h.feed(h.fw.frame(later), 0.2);
  acks = of_type(h.poll(0.2), proto::MsgType::StripAck);
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].as<proto::StripAck>().strip_seq, 0u);
  EXPECT_EQ(h.core.stats().strips_duplicate, 1u);
  EXPECT_EQ(h.core.map().count_code(mapping::Cell{-2, 4}), 3);

  // Strips 1 and 2 lost, 3 arrives: one gap, two missing; 1 arrives late: one missing.
  s.strip_seq = 3;
  h.feed(h.fw.frame(s), 0.3);
  EXPECT_EQ(h.core.stats().strip_seq_gaps, 1u);
  EXPECT_EQ(h.core.stats().strips_missing, 2u);
  s.strip_seq = 1;
  h.feed(h.fw.frame(s), 0.4);
  EXPECT_EQ(h.core.stats().strips_missing, 1u);
  EXPECT_EQ(h.core.stats().strips_received, 4u);
  EXPECT_EQ(h.core.stats().strips_applied, 3u);
  EXPECT_EQ(h.core.stats().strips_acked, 4u);
}

// PoseCorrections at the configured rate: 100 telemetries 0.1001 s apart; a correction is due
// 1/r s after the previous one and goes out on the first telemetry at or after that time, i.e.
// every ceil((1/r) / 0.1001) telemetries: every 10, 5, 2 for r = 1, 2, 5 -> 10, 20, 50 in all.
class PoseRate : public ::testing::TestWithParam<double> {};

TEST_P(PoseRate, SentAtConfiguredRate) {
  BridgeConfig cfg = quiet_config();
  cfg.pose_correction_hz = GetParam();
  Harness h(cfg);
  h.feed(h.fw.frame(FakeFirmware::hello()), 0.0);
  size_t count = 0;
  uint32_t last_time_ms = 0;
  for (int i = 0; i < 100; ++i) {
    const double now = 0.1001 * i;
    h.feed(h.fw.frame(FakeFirmware::telemetry(100u * static_cast<uint32_t>(i), 10 * i, 0, 0)), now);
    for (const RxFrame& f : of_type(h.poll(now), proto::MsgType::PoseCorrection)) {
      const auto c = f.as<proto::PoseCorrection>();
      EXPECT_GE(c.time_ms, last_time_ms);  // always refers to a recent telemetry
      last_time_ms = c.time_ms;
      EXPECT_EQ(c.time_ms, 100u * static_cast<uint32_t>(i));
      EXPECT_NEAR(c.x_mm, 10 * i, 1);
      ++count;
    }
  }
  EXPECT_EQ(count, static_cast<size_t>(std::lround(10.0 * GetParam())));
}
INSTANTIATE_TEST_SUITE_P(Rates, PoseRate, ::testing::Values(1.0, 2.0, 5.0));

TEST(LinkCore, AckedCorrectionShiftsOdometryBaseline) {
  // The firmware applies a correction of +0.2 m in y: later telemetry is shifted by it, which is
  // no motion. Feed an IMU-free straight drive; the fused pose must not jump by the shift.
  BridgeConfig cfg = quiet_config();
  cfg.pose_correction_hz = 0.0;
  Harness h(cfg);
  h.feed(h.fw.frame(FakeFirmware::hello()), 0.0);
  h.feed(h.fw.frame(FakeFirmware::telemetry(0, 0, 0, 0)), 0.0);
  h.feed(h.fw.frame(FakeFirmware::telemetry(100, 100, 0, 0)), 0.1);
  EXPECT_NEAR(h.core.fused_pose().x_m, 0.1, 1e-9);
  // A board reset makes the core send one correction (re-registration at the kept pose).
  h.fw.reset();
  h.feed(h.fw.frame(FakeFirmware::hello()), 0.15);
  h.feed(h.fw.frame(FakeFirmware::telemetry(5, 0, 0, 0)), 0.2);  // board reset at its origin
  const auto corr = of_type(h.poll(0.2), proto::MsgType::PoseCorrection);
  ASSERT_EQ(corr.size(), 1u);
  proto::Ack ack{};
  ack.acked_type = static_cast<uint8_t>(proto::MsgType::PoseCorrection);
  ack.acked_seq = corr[0].seq;
  ack.result = 0;
  h.feed(h.fw.frame(ack), 0.25);
  EXPECT_EQ(h.core.stats().pose_corrections_applied, 1u);
  // Firmware now reports the corrected pose (0.1, 0) and drives on 0.05 m.
  h.feed(h.fw.frame(FakeFirmware::telemetry(105, 150, 0, 0)), 0.3);
  EXPECT_NEAR(h.core.fused_pose().x_m, 0.15, 1e-6);
  EXPECT_NEAR(h.core.fused_pose().y_m, 0.0, 1e-6);
}

TEST(LinkCore, SonarScanMarksEchoCellAndClearsBeam) {
  Harness h;
  h.feed(h.fw.frame(FakeFirmware::hello()), 0.0);
  h.feed(h.fw.frame(FakeFirmware::ring()), 0.0);
  h.feed(h.fw.frame(FakeFirmware::telemetry(0, 0, 0, 0)), 0.0);
  proto::SonarScan s{};
  s.time_ms = 0;
  s.count = 1;
  s.readings[0] = proto::SonarReading{0, 1000, 0, 0};  // sensor 0 looks along +x from (0.09, 0)
  for (int k = 0; k < 5; ++k) h.feed(h.fw.frame(s), 0.01 * k);
  // Echo 1.0 m from the sensor at x = 0.09: world x = 1.09 m, 1 cm before the near face of cell
  // (22, 0) of 5 cm cells, where the sonar model puts it (an occupied cell echoes from its face).
  const mapping::GlobalMap& m = h.core.map();
  EXPECT_GT(std::max(m.logodds(mapping::Cell{21, 0}), m.logodds(mapping::Cell{22, 0})), 0.0);
  EXPECT_LT(m.logodds(mapping::Cell{10, 0}), 0.0);     // x = 0.525 m: inside the beam, free
  EXPECT_FALSE(m.logodds_seen(mapping::Cell{30, 0}));  // beyond the echo: untouched
  EXPECT_EQ(h.core.stats().sonar_readings_used, 5u);
}

TEST(LinkCore, SweptSonarReadingsAreMappedAtTheirServoBearings) {
  // The Uno's swept sonar: one HC-SR04 on a servo 50 mm ahead of the centre, 13 steps from -90 to
  // +90 degrees; readings carry the step as their sensor index. Step 12 (+90 deg) sees a wall 1 m
  // to the left, step 6 (straight ahead) sees nothing: the echo must land on the left.
  Harness h;
  proto::Hello hello = FakeFirmware::hello();
  hello.sonar_count = 1;
  h.feed(h.fw.frame(hello), 0.0);
  h.feed(h.fw.frame(proto::SonarMounts{13, 50, 0, 0, static_cast<uint16_t>(-16384), 2731}), 0.0);
  h.feed(h.fw.frame(FakeFirmware::telemetry(0, 0, 0, 0)), 0.0);
  proto::SonarScan s{};
  s.count = 2;
  s.readings[0] = proto::SonarReading{12, 1000, 0, 0};
  s.readings[1] = proto::SonarReading{6, 0, static_cast<uint8_t>(Status::NoEcho), 0};
  for (int k = 0; k < 5; ++k) h.feed(h.fw.frame(s), 0.01 * k);
  const mapping::GlobalMap& m = h.core.map();
  // +90 deg is bearing -16384 + 12 * 2731 = 16388 bam (90.02 deg): the echo at (0.05, 1.0) m.
  EXPECT_GT(m.logodds(m.cell_of(0.05, 1.0)), 0.0);
  EXPECT_LE(m.logodds(m.cell_of(1.05, 0.0)), 0.0);  // no obstacle mapped straight ahead
  EXPECT_LT(m.logodds(m.cell_of(0.55, 0.0)), 0.0);  // step 6's no-echo clears ahead
  EXPECT_EQ(h.core.stats().sonar_readings_used, 10u);
}

TEST(LinkCore, ScansBeforeTheSonarMountsAreNotMappedAndAskForThem) {
  Harness h;
  h.feed(h.fw.frame(FakeFirmware::hello()), 0.0);
  h.poll(0.0);
  h.feed(h.fw.frame(FakeFirmware::telemetry(0, 0, 0, 0)), 0.0);
  proto::SonarScan s{};
  s.count = 1;
  s.readings[0] = proto::SonarReading{0, 1000, 0, 0};
  h.feed(h.fw.frame(s), 0.1);
  EXPECT_EQ(h.core.stats().scans_without_mounts, 1u);
  EXPECT_EQ(h.core.stats().sonar_readings_used, 0u);
  EXPECT_EQ(of_type(h.poll(0.1), proto::MsgType::HelloRequest).size(), 1u);  // asks again
  h.feed(h.fw.frame(FakeFirmware::ring()), 0.2);
  h.feed(h.fw.frame(s), 0.3);
  EXPECT_EQ(h.core.stats().sonar_readings_used, 1u);
}

TEST(LinkCore, StatsLineAndReportNameTheCounters) {
  Harness h;
  h.feed({0x01, 0x02, 0x03, 0x00}, 0.0);
  h.feed(h.fw.frame(FakeFirmware::hello()), 0.0);
  const nlohmann::ordered_json j = h.core.report_json();
  EXPECT_EQ(j["link"]["resyncs"], 1);
  EXPECT_EQ(j["link"]["hellos"], 1);
  EXPECT_EQ(j["firmware"]["board"], "testboard");
  EXPECT_NE(h.core.stats_line().find("resyncs 1"), std::string::npos);
}

TEST(LinkCore, MemoryPipeCarriesBytesBothWays) {
  MemoryPipe pipe;
  size_t n = 0;
  const uint8_t msg[3] = {1, 2, 3};
  ASSERT_EQ(pipe.a().write(msg, 3, &n), Status::Ok);
  EXPECT_EQ(n, 3u);
  uint8_t buf[8];
  ASSERT_EQ(pipe.b().read(buf, sizeof(buf), &n), Status::Ok);
  ASSERT_EQ(n, 3u);
  EXPECT_EQ(buf[2], 3);
  ASSERT_EQ(pipe.b().write(msg, 2, &n), Status::Ok);
  ASSERT_EQ(pipe.a().read(buf, 1, &n), Status::Ok);
  EXPECT_EQ(n, 1u);
  EXPECT_EQ(pipe.a().pending(), 1u);
  pipe.set_broken(true);
  EXPECT_EQ(pipe.a().read(buf, 1, &n), Status::Invalid);
  EXPECT_EQ(pipe.a().last_error(), "pipe broken");
}

TEST(LinkCore, PumpsTheImuSourceUpToEachTelemetry) {
  // The core reads its IMU source up to each telemetry's time (plus the one sample after it) and
  // hands the samples to the fusion (tests/fusion/odometry_fusion_test.cpp tests what it does
  // with them).
  fusion::SimulatedImu imu;
  BridgeCore core(quiet_config(), &imu);
  FakeFirmware fw;
  auto feed = [&](const std::vector<uint8_t>& b, double now) {
    core.on_bytes(b.data(), b.size(), now);
  };
  feed(fw.frame(FakeFirmware::hello()), 0.0);
  for (int k = 0; k <= 200; ++k) {
    fusion::ImuSample s;
    s.time_s = 0.005 + 0.01 * k;  // 0.005 .. 2.005 s
    imu.push(s);
  }
  for (int i = 0; i <= 10; ++i) {
    feed(fw.frame(FakeFirmware::telemetry(100u * static_cast<uint32_t>(i), 0, 0, 0)), 0.1 * i);
  }
  EXPECT_EQ(core.stats().imu_samples, 100u);
  EXPECT_EQ(imu.pending(), 100u);  // plus one read ahead, queued in the fusion
  // Ten quiet intervals (no count, motors off); a rest update needs the previous interval quiet
  // too, so the first one only arms it.
  EXPECT_EQ(core.ekf().counters(fusion::Meas::Gyro).applied, 9u);
}

TEST(LinkCore, UnknownExplorerIsRejected) {
  EXPECT_THROW(BridgeCore(quiet_config("spiral")), std::invalid_argument);
}

}  // namespace
}  // namespace hm::link
