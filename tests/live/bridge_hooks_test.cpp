// publish_bridge(): what a BridgeCore fed by a scripted firmware shows on the live view (pose,
// telemetry-rate trajectory, statistics, the firmware's health from its StatusLogs, the time-series
// sample), and the rate limit that keeps it cheap in a fast loop.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../bridge/link_test_util.hpp"
#include "hm/bridge/live/bridge_hooks.hpp"

namespace {

using hm::link::testing::FakeFirmware;
using nlohmann::json;

TEST(BridgeHooks, PublishesPoseTrajectoryAndStats) {
  hm::link::BridgeConfig cfg;
  cfg.explore = "none";
  hm::link::BridgeCore core(cfg);
  FakeFirmware fw;
  double now_s = 0.0;
  std::vector<uint8_t> tx;
  const auto feed = [&](const std::vector<uint8_t>& bytes) {
    core.on_bytes(bytes.data(), bytes.size(), now_s);
    core.poll(now_s, tx);
  };
  feed(fw.frame(FakeFirmware::hello()));
  ASSERT_TRUE(core.linked());

  hm::live::LiveServerConfig scfg;
  scfg.port = 0;
  hm::live::LiveSession live(scfg);  // not started: the hub alone is under test
  const hm::mapping::Pose2 truth{0.5, 0.0, 0.0};
  // 1 m along x in 20 telemetry frames of 50 mm; published once at the end
  for (int i = 0; i <= 20; ++i) {
    now_s = 0.1 * i;
    feed(fw.frame(FakeFirmware::telemetry(uint32_t(100 * i), 50 * i, 0, 0)));
  }
  ASSERT_GE(core.trajectory().size(), 20U);
  hm::live::publish_bridge(live, core, &truth, true);
  live.view.tick();
  const json s = json::parse(live.view.snapshot_json());
  // every telemetry point (50 mm apart, above the 10 mm thinning) is on the page's trajectory
  EXPECT_GE(s["traj"].size(), core.trajectory().size());
  EXPECT_NEAR(s["pose"]["x"].get<double>(), core.fused_pose().x_m, 1e-3);
  EXPECT_NEAR(s["traj"].back()[0].get<double>(), core.fused_pose().x_m, 1e-3);
  EXPECT_EQ(s["truth"]["x"], 0.5);
  EXPECT_EQ(s["stats"]["linked"], true);
  EXPECT_EQ(s["stats"]["link"]["hellos"], 1);
  EXPECT_EQ(live.trajectory_cursor, core.trajectory().size());

  // not forced: the first call is due, an immediate second one is not (nothing new published)
  hm::live::publish_bridge(live, core, &truth);
  live.view.tick();
  const uint64_t seq = live.view.seq();
  hm::live::publish_bridge(live, core, &truth);
  EXPECT_FALSE(live.view.tick());
  EXPECT_EQ(live.view.seq(), seq);
}

TEST(BridgeHooks, FirmwareHealthAndTheSeriesSample) {
  hm::link::BridgeConfig cfg;
  cfg.explore = "none";
  hm::link::BridgeCore core(cfg);
  FakeFirmware fw;
  std::vector<uint8_t> tx;
  const auto feed = [&](const std::vector<uint8_t>& bytes, double now_s) {
    core.on_bytes(bytes.data(), bytes.size(), now_s);
    core.poll(now_s, tx);
  };
  feed(fw.frame(FakeFirmware::hello()), 0.0);
  ASSERT_TRUE(core.linked());
  EXPECT_TRUE(core.report_json()["firmware_health"]["min_free_stack_bytes"]
                  .is_null());  // nothing reported yet
  const auto status = [](uint16_t event, uint16_t stack, uint16_t overruns, uint16_t worst_us) {
    hm::proto::StatusLog s{};
    s.event_id = event;
    s.free_stack_bytes = stack;
    s.loop_overruns = overruns;
    s.worst_tick_us = worst_us;
    return s;
  };
  constexpr auto kPeriodic = static_cast<uint16_t>(hm::proto::EventId::Periodic);
  constexpr auto kBoot = static_cast<uint16_t>(hm::proto::EventId::Boot);
  feed(fw.frame(status(kPeriodic, 900, 65530, 4100)), 0.1);  // joined a long run: 65530 so far
  feed(fw.frame(status(kPeriodic, 850, 3, 3000)), 0.2);      // wrapped: 9 more
  feed(fw.frame(status(kBoot, 1000, 0, 100)), 0.3);          // a new boot starts at 0
  feed(fw.frame(status(kPeriodic, 870, 2, 2000)), 0.4);      // 2 more
  feed(fw.frame(status(kPeriodic, 990, 1, 100)), 0.5);       // backwards, its Boot log lost: 1 more
  const json h = core.report_json()["firmware_health"];
  EXPECT_EQ(h["status_logs"], 5);
  EXPECT_EQ(h["loop_overruns"], 65530 + 9 + 2 + 1);
  EXPECT_EQ(h["worst_tick_us"], 4100);
  EXPECT_EQ(h["min_free_stack_bytes"], 850);
  EXPECT_EQ(h["resets"], core.stats().board_resets);

  hm::live::LiveServerConfig scfg;
  scfg.port = 0;
  hm::live::LiveSession live(scfg);
  hm::live::publish_bridge(live, core, nullptr, true,
                           {{"coverage", 0.5}, {"estimate_error_m", 0.04}}, 12.5);
  live.view.tick();
  const json s = json::parse(live.view.snapshot_json());
  EXPECT_EQ(s["stats"]["coverage"], 0.5);  // the figures join the report
  EXPECT_EQ(s["stats"]["firmware_health"]["loop_overruns"], h["loop_overruns"]);
  ASSERT_EQ(s["series"].size(), 1U);
  const json& p = s["series"][0];
  EXPECT_EQ(p["t"], 12.5);
  EXPECT_EQ(p["coverage"], 0.5);
  EXPECT_EQ(p["pose_error_m"], 0.04);
  const json& l = s["stats"]["link"];
  EXPECT_EQ(p["link_errors"],
            l["crc_errors"].get<int>() + l["frames_lost"].get<int>() + l["resyncs"].get<int>());
  EXPECT_FALSE(p.contains("accuracy"));  // not measured, not zero
}

}  // namespace
