// Link faults end to end: FaultPeer itself (pass-through, determinism, rates), the bridge's
// resynchronisation after garbage, and short lab_arena missions with the real firmware and the
// in-process bridge under byte faults at 1e-4 .. 1e-2, bursts, a board reset and a bridge restart.
#include <gtest/gtest.h>

#include <cstdio>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "hm/bridge/link/bridge_core.hpp"
#include "hm/proto/frame.hpp"
#include "hm/proto/messages.hpp"
#include "hm/sim/fault_peer.hpp"
#include "hm/sim/rng.hpp"

namespace {

using namespace hm;
using namespace hm::sim;

const std::string kSrc = HM_SOURCE_DIR;

/// Records what reaches it; sends nothing.
class SinkPeer final : public LinkPeer {
 public:
  void from_firmware(const uint8_t* d, size_t n, double) override {
    got.insert(got.end(), d, d + n);
  }
  void to_firmware(double, std::vector<uint8_t>&) override {}
  std::vector<uint8_t> got;
};

template <typename M>
std::vector<uint8_t> wire(proto::FrameEncoder& enc, const M& m) {
  uint8_t buf[proto::kMaxWireFrameBytes];
  size_t n = 0;
  EXPECT_EQ(enc.encode(m, buf, sizeof(buf), &n), Status::Ok);
  return std::vector<uint8_t>(buf, buf + n);
}

std::vector<uint8_t> telemetry_stream(int frames) {
  proto::FrameEncoder enc;
  std::vector<uint8_t> out(1, proto::kFrameDelimiter);
  for (int i = 0; i < frames; ++i) {
    proto::Telemetry t{};
    t.time_ms = static_cast<uint32_t>(100 * i);
    t.x_mm = i;
    const std::vector<uint8_t> f = wire(enc, t);
    out.insert(out.end(), f.begin(), f.end());
  }
  return out;
}

TEST(FaultPeer, PassesBytesUnchangedWithoutFaults) {
  SinkPeer sink;
  FaultPeer fp(&sink, FaultConfig{}, FaultConfig{}, 7);
  const std::vector<uint8_t> s = telemetry_stream(200);
  fp.from_firmware(s.data(), s.size(), 0.0);
  EXPECT_EQ(sink.got, s);
  EXPECT_EQ(fp.up().faults(), 0u);
  EXPECT_EQ(fp.up_watch().frames_sent, 200u);
  EXPECT_EQ(fp.up_watch().frames_delivered, 200u);
  EXPECT_EQ(fp.up_watch().frames_rejected, 0u);
}

TEST(FaultPeer, SameSeedSameFaultsAndRatesAsConfigured) {
  const std::vector<uint8_t> s = telemetry_stream(4000);
  FaultConfig c = FaultConfig::uniform(1e-2);
  c.burst_rate = 1e-3;
  c.burst_bytes = 16;
  SinkPeer a, b, other;
  FaultPeer fa(&a, c, FaultConfig{}, 11), fb(&b, c, FaultConfig{}, 11),
      fo(&other, c, FaultConfig{}, 12);
  fa.from_firmware(s.data(), s.size(), 0.0);
  fb.from_firmware(s.data(), s.size(), 0.0);
  fo.from_firmware(s.data(), s.size(), 0.0);
  EXPECT_EQ(a.got, b.got);
  EXPECT_NE(a.got, other.got);
  const double n = static_cast<double>(s.size());
  // Each kind at 2.5e-3 per byte: expected n / 400 (about 240 here), binomial sd about 15.
  for (uint64_t k : {fa.up().dropped, fa.up().flipped, fa.up().duplicated, fa.up().inserted}) {
    EXPECT_NEAR(static_cast<double>(k), n * 2.5e-3, 6.0 * std::sqrt(n * 2.5e-3)) << "fault count";
  }
  EXPECT_GT(fa.up().bursts, 0u);
  EXPECT_LE(fa.up().burst_bytes, fa.up().bursts * 16u);  // the last burst may be cut short
  EXPECT_GT(fa.up().burst_bytes, (fa.up().bursts - 1) * 16u);
  EXPECT_EQ(fa.up().bytes_out, a.got.size());
  EXPECT_GT(fa.up_watch().frames_lost(), 0u);
  EXPECT_LT(fa.up_watch().frames_delivered, fa.up_watch().frames_sent);
}

// Garbage of any length and content between two frames costs at most the frame right after it
// (when the garbage does not end with a delimiter the two merge): the next one always decodes.
TEST(FaultPeer, BridgeResynchronisesWithinOneFrameAfterGarbage) {
  link::BridgeConfig cfg;
  cfg.explore = "none";
  link::BridgeCore core(cfg);
  proto::FrameEncoder enc;
  Rng rng(3);
  std::vector<uint8_t> out;
  for (int trial = 0; trial < 300; ++trial) {
    const size_t len = 1 + static_cast<size_t>(rng.next_u64() % 400);
    std::vector<uint8_t> g(len);
    for (uint8_t& x : g) x = static_cast<uint8_t>(rng.next_u64() & 0xFFu);
    core.on_bytes(g.data(), g.size(), trial);
    proto::Ping p{};
    p.token = static_cast<uint32_t>(trial);
    const std::vector<uint8_t> a = wire(enc, p), b = wire(enc, p);
    const uint64_t ok0 = core.stats().frames_ok;
    core.on_bytes(a.data(), a.size(), trial);
    const uint64_t after_a = core.stats().frames_ok;
    core.on_bytes(b.data(), b.size(), trial);
    ASSERT_EQ(core.stats().frames_ok, after_a + 1)
        << "trial " << trial << ": " << len << " bytes of garbage";
    EXPECT_LE(ok0 + 1, after_a + 1);
    core.poll(trial, out);
  }
  EXPECT_GT(core.stats().resyncs, 0u);
}

// ---------------------------------------------------------------- missions

constexpr double kMissionS = 75.0;

FaultMission mission(FaultConfig up, FaultConfig down) {
  FaultMission m;
  m.world_path = kSrc + "/host_sim/worlds/lab_arena.yaml";
  m.seed = 21;
  m.sim_s = kMissionS;
  m.settle_s = 10.0;
  m.up = up;
  m.down = down;
  return m;
}

const FaultRunResult& baseline() {
  static const FaultRunResult r = run_fault_mission(mission(FaultConfig{}, FaultConfig{}));
  return r;
}

uint64_t bstat(const FaultRunResult& r, const char* key) {
  return r.bridge.at("link").at(key).get<uint64_t>();
}

/// The checks every fault run without a bridge restart must pass (@p check_unsent: also that
/// the firmware sent every strip it evicted).
void expect_complete(const FaultRunResult& r, double coverage_margin, bool check_unsent = true) {
  EXPECT_EQ(r.stop_reason, "max-sim-s") << "the run ended early (watchdog = a firmware hang)";
  EXPECT_NEAR(r.sim_s, kMissionS, 0.01);
  EXPECT_GT(r.strips_sent, 0u);
  // Every evicted strip (numbers 0..highest of each boot) was sent and received intact; the
  // firmware may still drop a queued strip that was sent and is waiting for its ack.
  std::string unsent;
  for (const auto& [boot, seq] : r.unsent)
    unsent += " " + std::to_string(boot) + ":" + std::to_string(seq);
  if (check_unsent) {
    EXPECT_EQ(r.strips_never_sent, 0u)
        << "the firmware dropped evicted strips before sending them (boot:strip)" << unsent;
  }
  EXPECT_EQ(r.strips_never_delivered, 0u) << "strips sent but never received intact";
  EXPECT_EQ(bstat(r, "strips_missing"), 0u);
  EXPECT_EQ(r.bridge_strips_applied_total, r.strips_sent)
      << "every strip sent applied exactly once";
  EXPECT_EQ(r.loop_overruns, 0);
  EXPECT_GE(r.coverage, baseline().coverage - coverage_margin);
  EXPECT_TRUE(r.bridge.at("linked").get<bool>());
}

TEST(FaultMissionTest, FaultFreeBaselineIsClean) {
  const FaultRunResult& r = baseline();
  expect_complete(r, 0.0);
  EXPECT_EQ(r.up.faults() + r.down.faults(), 0u);
  EXPECT_EQ(bstat(r, "crc_errors"), 0u);
  EXPECT_EQ(bstat(r, "frames_lost"), 0u);
  EXPECT_EQ(bstat(r, "resyncs"), 0u);
  EXPECT_EQ(r.firmware.at("rx_rejected").get<int>(), 0);
  EXPECT_GT(r.coverage, 0.3) << "the mission is too short to test anything";
}

/// One mission with byte faults at @p rate both ways (robot and fault seed @p seed): every check
/// of expect_complete, strips included, and resynchronisation within a frame.
void byte_fault_run(double rate, double coverage_margin, uint64_t seed = 21) {
  SCOPED_TRACE("rate " + std::to_string(rate) + ", seed " + std::to_string(seed));
  FaultMission m = mission(FaultConfig::uniform(rate), FaultConfig::uniform(rate));
  m.seed = seed;
  const FaultRunResult r = run_fault_mission(m);
  EXPECT_GT(r.up.faults(), 0u);  // (the downlink carries ~10 kB: at 1e-4 it may see no fault)
  expect_complete(r, coverage_margin);
  EXPECT_GT(bstat(r, "resyncs"), 0u);
  // Resynchronisation within one frame: one byte fault costs at most the frame it hits and,
  // when it destroys or forges a delimiter, its neighbour. A decoder that stayed out of step
  // after garbage would lose far more.
  EXPECT_LE(r.up_watch.frames_lost(), 2 * r.up.faults());
  EXPECT_LE(r.down_watch.frames_lost(), 2 * r.down.faults());
  EXPECT_LE(r.up_watch.frames_lost(), r.up_watch.frames_sent / 2)
      << "too many frames lost to test anything";
}

TEST(FaultMissionTest, ByteFaultsAt1em4And1em3) {
  byte_fault_run(1e-4, 0.02);
  byte_fault_run(1e-3, 0.05);
}

// At 1e-2 (one frame in three or four damaged) every strip of the boot is still applied exactly
// once, after the fault-free settle. Three seeds: with seed 4 the SonarMounts after the Hello was
// lost, every scan was dropped until it came, and the explorer planned on the empty map meanwhile:
// its final sweep saw nothing new and it reported "done" at 0.27 coverage (the bridge now plans
// only once the mounts are known).
TEST(FaultMissionTest, ByteFaultsAt1em2EveryStripExactlyOnce) {
  for (const uint64_t seed : {21u, 4u, 9u}) byte_fault_run(1e-2, 0.15, seed);
}

// A reset under byte faults once lost the new boot's first strips: the re-registering
// PoseCorrection moved the pose far from the new origin and the window evicted a burst of strips
// into the full queue. The firmware now restarts its window on such a jump and defers scrolls
// while the queue is full.
// A watchdog reset loses no strip (issue 16): the queue lives in .noinit RAM, sealed by a
// checksum, so the strips not yet acked survive the reset and are sent again, numbered on from
// the old boot under the same Hello::strip_epoch, and the bridge applies each exactly once. The
// link is cut for 1.5 s before each reset so that the queue holds strips the bridge never got when
// it comes. Three reset times, since what is queued and on the wire at the reset is a matter of
// timing.
TEST(FaultMissionTest, WatchdogResetLosesNoStrip) {
  size_t queued = 0;
  for (double at_s : {29.0, 30.0, 32.0}) {
    FaultMission m = mission(FaultConfig::uniform(1e-3), FaultConfig::uniform(1e-3));
    m.reset_at_s = {at_s};
    m.link_cuts_s = {{at_s - 1.5, at_s}};
    const FaultRunResult r = run_fault_mission(m);
    EXPECT_GE(bstat(r, "board_resets"), 1u) << at_s;
    EXPECT_EQ(bstat(r, "boots_continuing_strips"), 1u) << at_s << ": the queue was not kept";
    EXPECT_EQ(bstat(r, "boots_restarting_strips"), 0u) << at_s;
    EXPECT_EQ(r.stop_reason, "max-sim-s") << at_s;
    EXPECT_GT(r.strips_sent, 0u);
    EXPECT_EQ(r.strips_never_sent, 0u) << at_s;
    EXPECT_EQ(r.strips_never_delivered, 0u) << at_s << ": a strip was lost across the reset";
    EXPECT_EQ(r.lost_not_in_flight, 0u) << at_s;
    EXPECT_EQ(bstat(r, "strips_missing"), 0u) << at_s;
    EXPECT_EQ(r.bridge_strips_applied_total, r.strips_sent)
        << at_s << ": every strip applied exactly once";
    EXPECT_EQ(r.loop_overruns, 0);
    EXPECT_GE(r.coverage, baseline().coverage - 0.15);
    queued += r.queued_at_reset;
    std::printf(
        "watchdog reset at %.1f s: %zu strips sent, %zu queued unacked at the reset, "
        "%zu lost\n",
        at_s, r.strips_sent, r.queued_at_reset, r.strips_never_delivered);
  }
  EXPECT_GT(queued, 0u) << "no reset came with unacked strips: the test tests nothing";
}

// A power-on reset: the reset cause makes the new boot start an empty queue numbered from 0 under a
// new epoch (on a board the RAM's content is undefined after power-up, and the checksum would
// refuse it as well), and the strips it held are lost (at most those).
TEST(FaultMissionTest, PowerOnResetLosesOnlyTheQueuedStrips) {
  FaultMission m = mission(FaultConfig::uniform(1e-3), FaultConfig::uniform(1e-3));
  m.reset_at_s = {30.0};
  m.reset_watchdog = false;
  m.link_cuts_s = {{28.5, 30.0}};
  const FaultRunResult r = run_fault_mission(m);
  EXPECT_GE(bstat(r, "board_resets"), 1u);
  EXPECT_EQ(bstat(r, "boots_continuing_strips"), 0u);
  EXPECT_EQ(bstat(r, "boots_restarting_strips"), 1u)
      << "the report does not say strips may be lost";
  EXPECT_EQ(r.stop_reason, "max-sim-s");
  EXPECT_EQ(r.strips_never_sent, 0u);
  EXPECT_GT(r.queued_at_reset, 0u) << "nothing queued at the reset: the test tests nothing";
  EXPECT_LE(r.strips_never_delivered, r.queued_at_reset);
  EXPECT_EQ(r.bridge_strips_applied_total + r.strips_never_delivered, r.strips_sent)
      << "every strip delivered applied exactly once";
  EXPECT_GE(r.coverage, baseline().coverage - 0.15);
  std::printf("power-on reset at 30.0 s: %zu strips sent, %zu queued unacked, %zu lost\n",
              r.strips_sent, r.queued_at_reset, r.strips_never_delivered);
}

TEST(FaultMissionTest, BridgeRestartRelinksAndMapsAgain) {
  FaultMission m = mission(FaultConfig::uniform(1e-3), FaultConfig::uniform(1e-3));
  m.bridge_restart_at_s = {35.0};
  const FaultRunResult r = run_fault_mission(m);
  EXPECT_EQ(r.stop_reason, "max-sim-s");
  EXPECT_EQ(r.bridges, 2u);
  EXPECT_TRUE(r.bridge.at("linked").get<bool>()) << "the new bridge never got a Hello";
  EXPECT_GE(bstat(r, "hellos"), 1u);
  EXPECT_GT(bstat(r, "telemetry"), 0u);
  EXPECT_GT(bstat(r, "strips_applied") + bstat(r, "sonar_readings_used"), 0u)
      << "no mapping after the restart";
  EXPECT_GT(r.coverage, 0.1);
  EXPECT_EQ(r.loop_overruns, 0);
}

}  // namespace
