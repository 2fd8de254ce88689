// The bridge core's parts alone: StripTracker (table-driven), PoseCorrections, ScanRegistration,
// the wire conversions and the counters' table.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "hm/bridge/link/link_stats.hpp"
#include "hm/bridge/link/pose_corrections.hpp"
#include "hm/bridge/link/strip_tracker.hpp"
#include "hm/bridge/link/wire.hpp"
#include "hm/bridge/mapping/scan_registration.hpp"
#include "hm/status.hpp"

namespace hm::link {
namespace {

struct StripCase {
  const char* name;
  std::vector<int> seqs;      ///< strip numbers in arrival order; -1 = board reset
  std::vector<bool> applied;  ///< on_strip()'s answer per strip (resets skipped)
  uint64_t missing, gaps, duplicates;
};

class StripTable : public ::testing::TestWithParam<StripCase> {};

TEST_P(StripTable, NewDuplicateAndMissing) {
  const StripCase& c = GetParam();
  StripTracker t;
  std::vector<bool> got;
  for (int s : c.seqs) {
    if (s < 0) {
      t.on_board_reset();
    } else {
      got.push_back(t.on_strip(static_cast<uint16_t>(s)));
    }
  }
  EXPECT_EQ(got, c.applied);
  EXPECT_EQ(t.missing(), c.missing);
  EXPECT_EQ(t.seq_gaps(), c.gaps);
  EXPECT_EQ(t.duplicates(), c.duplicates);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, StripTable,
    ::testing::Values(
        StripCase{"in_order", {0, 1, 2, 3}, {true, true, true, true}, 0, 0, 0},
        StripCase{"retransmission", {0, 1, 1, 2, 0}, {true, true, false, true, false}, 0, 0, 2},
        StripCase{"gap_then_late_arrival", {0, 3, 1}, {true, true, true}, 1, 1, 0},
        StripCase{"gap_never_filled", {0, 4}, {true, true}, 3, 1, 0},
        StripCase{"wraps_at_65536", {65534, 65535, 0, 1}, {true, true, true, true}, 0, 0, 0},
        StripCase{"reset_then_first_is_2", {0, 1, -1, 2}, {true, true, true}, 2, 1, 0},
        StripCase{"reset_then_0_is_new", {0, 1, -1, 0, 1}, {true, true, true, true}, 0, 0, 0},
        StripCase{"missing_kept_over_reset", {0, 2, -1, 0}, {true, true, true}, 1, 1, 0}),
    [](const ::testing::TestParamInfo<StripCase>& i) { return std::string(i.param.name); });

// A new boot that kept its unacked strips numbers on from the old boot's: a resent strip already
// applied is a duplicate, one never received is new, and nothing counts as missing; a boot that
// restarts at 0 starts a fresh numbering.
TEST(StripTracker, ABootThatContinuesTheNumberingKeepsItsHistory) {
  StripTracker t;
  for (uint16_t s = 0; s < 10; ++s) EXPECT_TRUE(t.on_strip(s));
  t.on_board_reset(true);
  EXPECT_FALSE(t.on_strip(8));  // acked before the reset, ack lost: resent, not applied twice
  EXPECT_TRUE(t.on_strip(10));  // queued, never received
  EXPECT_TRUE(t.on_strip(11));  // the new boot's first own strip
  EXPECT_EQ(t.missing(), 0u);
  EXPECT_EQ(t.duplicates(), 1u);
  t.on_board_reset(false);
  EXPECT_TRUE(t.on_strip(0));  // numbering from 0: a different strip than the old 0
  EXPECT_TRUE(t.on_strip(1));
  EXPECT_EQ(t.missing(), 0u);
}

TEST(StripTracker, NumbersFarBehindTheWindowCountAsMissingForGood) {
  StripTracker t;
  t.on_strip(0);
  t.on_strip(5000);  // 4999 skipped; only the last kWindow are remembered, all count as missing
  EXPECT_EQ(t.missing(), 4999u);
  EXPECT_TRUE(t.on_strip(4990));  // a late one inside the window fills its place
  EXPECT_EQ(t.missing(), 4998u);
}

proto::Telemetry telemetry(uint32_t time_ms, int32_t x_mm, int32_t y_mm, uint16_t heading_bam) {
  proto::Telemetry t{};
  t.time_ms = time_ms;
  t.x_mm = x_mm;
  t.y_mm = y_mm;
  t.heading_bam = heading_bam;
  return t;
}

TEST(PoseCorrections, RateReregistrationAndAck) {
  PoseCorrections pc(2.0, 0.02);
  const proto::Telemetry t = telemetry(100, 1000, 0, 0);
  const geo::Pose2 fused{1.25, 0.0, 0.0};
  auto c = pc.due(t, fused, 0.0);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->x_mm, 1250);
  pc.sent(*c, t, 7, 0.0);
  EXPECT_FALSE(pc.due(t, fused, 0.4).has_value());  // 2 Hz: next at 0.5 s
  EXPECT_TRUE(pc.due(t, fused, 0.5).has_value());
  EXPECT_FALSE(pc.on_ack(8, true).has_value());  // not ours
  const auto shift = pc.on_ack(7, true);
  ASSERT_TRUE(shift.has_value());
  EXPECT_DOUBLE_EQ(shift->dx_m, 0.25);
  EXPECT_EQ(pc.counters().applied, 1u);
  EXPECT_FALSE(pc.on_ack(7, true).has_value());  // acknowledged once
  // Rate 0: only after a board reset, once.
  PoseCorrections off(0.0, 0.02);
  EXPECT_FALSE(off.due(t, fused, 10.0).has_value());
  off.on_board_reset();
  c = off.due(t, fused, 10.0);
  ASSERT_TRUE(c.has_value());
  off.sent(*c, t, 1, 10.0);
  EXPECT_FALSE(off.due(t, fused, 20.0).has_value());
  EXPECT_FALSE(off.on_ack(1, false).has_value());
  EXPECT_EQ(off.counters().rejected, 1u);
}

TEST(ScanRegistration, FusedPoseAtATimeFollowsTheFirmwareMotion) {
  mapping::ScanRegistration reg;
  // At t = 100 ms the firmware thinks (1, 0, 0) and the fused pose is (2, 1, +90 deg).
  reg.add_pose(100, geo::Pose2{1.0, 0.0, 0.0}, geo::Pose2{2.0, 1.0, geo::kPi / 2});
  // A batch taken 0.1 m further forward (firmware frame): 0.1 m along the fused heading (+y).
  const geo::Pose2 p = reg.fused_at(150, geo::Pose2{1.1, 0.0, 0.0});
  EXPECT_NEAR(p.x_m, 2.0, 1e-12);
  EXPECT_NEAR(p.y_m, 1.1, 1e-12);
  EXPECT_NEAR(p.theta_rad, geo::kPi / 2, 1e-12);
  // After a shift the batch's firmware pose is shifted too and lands at the same place.
  reg.on_firmware_pose_shifted(0.5, 0.0, 0.0);
  const geo::Pose2 q = reg.fused_at(150, geo::Pose2{1.6, 0.0, 0.0});
  EXPECT_NEAR(q.x_m, 2.0, 1e-12);
  EXPECT_NEAR(q.y_m, 1.1, 1e-12);
}

TEST(ScanRegistration, ReadingsWithoutAMountAreSkipped) {
  mapping::ScanRegistration reg;
  reg.set_mounts(sonar_mounts(proto::SonarMounts{2, 0, 0, 90, 0, 32768}, 0.26));
  mapping::GlobalMap map;
  // The robot's axis runs along the centres of the row y = 0.025 m.
  const geo::Pose2 at{0.0, 0.025, 0.0};
  const mapping::RangeReading r[] = {{0, 1.0, true}, {1, 0.0, false}, {5, 1.0, true}};
  EXPECT_EQ(reg.integrate(map, 0, at, r, 3), 2u);
  double best = -1.0;  // sensor 0's echo, 1 m ahead of it (x = 1.09 m, within a cell or so)
  for (double x = 1.0; x <= 1.2; x += 0.05)
    best = std::max(best, map.logodds(map.cell_of(x, 0.025)));
  EXPECT_GT(best, 0.0);
  EXPECT_LT(map.logodds(map.cell_of(-0.5, 0.025)), 0.0);    // sensor 1 (180 deg): no echo, clears
  EXPECT_FALSE(map.logodds_seen(map.cell_of(1.09, -1.0)));  // index 5 has no mount: nothing there
}

TEST(Wire, ReadingStatusesAndStripUnpacking) {
  proto::SonarScan s{};
  s.count = 4;
  s.readings[0] = proto::SonarReading{0, 1500, static_cast<uint8_t>(hm::Status::Ok), 0};
  s.readings[1] = proto::SonarReading{1, 0, static_cast<uint8_t>(hm::Status::NoEcho), 0};
  s.readings[2] = proto::SonarReading{2, 10, static_cast<uint8_t>(hm::Status::BelowMinRange), 0};
  s.readings[3] = proto::SonarReading{3, 0, static_cast<uint8_t>(hm::Status::AboveMaxRange), 0};
  const std::vector<mapping::RangeReading> r = range_readings(s);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_TRUE(r[0].echo);
  EXPECT_DOUBLE_EQ(r[0].range_m, 1.5);
  EXPECT_FALSE(r[1].echo);
  EXPECT_EQ(r[2].sensor_index, 3);
  EXPECT_FALSE(r[2].echo);

  proto::GridStrip g{};
  g.origin_x_cells = -4;
  g.origin_y_cells = 9;
  g.axis = static_cast<uint8_t>(proto::StripAxis::Column);
  g.length_cells = 3;
  g.cells_packed[0] = 0x21;  // cell 0 = 1, cell 1 = 2
  g.cells_packed[1] = 0x0F;  // cell 2 = 15
  const mapping::CountStrip c = count_strip(g);
  EXPECT_EQ(c.axis, proto::StripAxis::Column);
  EXPECT_EQ(c.codes, (std::vector<uint8_t>{1, 2, 15}));

  const std::vector<mapping::SonarMount> m =
      sonar_mounts(proto::SonarMounts{8, 0, 0, 90, 0, 8192}, 0.26);
  ASSERT_EQ(m.size(), 8u);
  EXPECT_NEAR(m[2].y_m, 0.09, 1e-12);
  EXPECT_NEAR(m[4].theta_rad, -geo::kPi, 1e-12);  // 180 deg wraps to -pi
}

TEST(LinkStats, OneTableForTheReportAndTheLogLine) {
  LinkStats s;
  s.bytes_rx = 120;
  s.resyncs = 3;
  s.last_rtt_s = 0.042;
  const nlohmann::ordered_json j = link_stats_json(s);
  EXPECT_EQ(j.size(), link_stat_fields().size());
  EXPECT_EQ(j.begin().key(), "bytes_rx");
  EXPECT_EQ(j["resyncs"], 3);
  const std::string line = link_stats_line(s);
  EXPECT_NE(line.find("rx 120 B"), std::string::npos) << line;
  EXPECT_NE(line.find("resyncs 3"), std::string::npos) << line;
  EXPECT_NE(line.find("rtt 42 ms"), std::string::npos) << line;
}

}  // namespace
}  // namespace hm::link
