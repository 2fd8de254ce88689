// publish_bridge(): what a BridgeCore fed by a scripted firmware shows on the live view (pose,
// telemetry-rate trajectory, statistics), and the rate limit that keeps it cheap in a fast loop.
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

}  // namespace
