// BridgeCore against the real firmware app (hm_app on the simulated HAL), in one process over the
// same byte stream a serial port would carry: handshake, keepalive, mode, pose corrections the
// firmware accepts, a board reset, and strips acknowledged. No world: the robot's encoders are
// driven directly and every sonar times out.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "hm/app/app.hpp"
#include "hm/bridge/link/bridge_core.hpp"
#include "hm/sim/sim_board.hpp"

namespace hm::link {
namespace {

struct Loop {
  explicit Loop(const std::string& explore) : core(config(explore)) {
    sim::SimBoard::instance().reset();
    boot();
  }
  static BridgeConfig config(const std::string& explore) {
    BridgeConfig c;
    c.explore = explore;
    c.stats_log_period_s = 0.0;
    return c;
  }
  void boot() { app::app_init(sim::SimBoard::instance().time_us(), app::BootInfo{1, 0}); }
  /// Runs firmware and bridge in lockstep for dt_s, 1 ms per step, adding counts to both
  /// encoders every 10 ms (straight ahead).
  void run(double dt_s, int32_t counts_per_10ms = 0) {
    sim::SimBoard& b = sim::SimBoard::instance();
    const int steps = static_cast<int>(dt_s * 1000.0 + 0.5);
    for (int i = 0; i < steps; ++i) {
      b.advance_us(1000);
      if (counts_per_10ms != 0 && i % 10 == 0)
        b.add_encoder_counts(counts_per_10ms, counts_per_10ms);
      app::app_step(b.time_us());
      now_s += 0.001;
      const std::vector<uint8_t> rx = b.take_tx();
      core.on_bytes(rx.data(), rx.size(), now_s);
      std::vector<uint8_t> tx;
      core.poll(now_s, tx);
      b.push_rx(tx.data(), tx.size());
    }
  }
  /// Encoder counts per 10 ms for about 0.3 m/s on this build's wheel geometry (measured: the
  /// bridge does not know it). Drives 1 s at 1 count per 10 ms first.
  int32_t counts_for_0_3_m_s() {
    const int32_t x0_mm = app::app_status().x_mm;
    run(1.0, 1);
    const double v_m_s = (app::app_status().x_mm - x0_mm) / 1000.0;
    return v_m_s <= 0.0 ? 1 : std::max<int32_t>(1, static_cast<int32_t>(std::lround(0.3 / v_m_s)));
  }
  BridgeCore core;
  double now_s = 0.0;
};

TEST(LinkFirmware, HandshakeKeepaliveModeAndCorrections) {
  Loop l("none");
  l.run(3.0);
  const LinkStats& s = l.core.stats();
  ASSERT_TRUE(l.core.linked()) << l.core.handshake_error();
  EXPECT_EQ(s.handshake_refusals, 0u);
  EXPECT_EQ(s.resyncs, 0u);
  EXPECT_EQ(s.decode_errors, 0u);
  EXPECT_GE(s.telemetry, 25u);             // 10 Hz
  EXPECT_GE(s.pongs, 10u);                 // 4 Hz pings answered
  EXPECT_TRUE(app::app_status().link_up);  // keepalive: the firmware sees a live link
  EXPECT_EQ(app::app_status().robot_mode, static_cast<uint8_t>(proto::RobotMode::Explore));
  EXPECT_GE(s.pose_corrections_applied, 4u);  // 2 Hz, accepted (time_ms matched a snapshot)
  EXPECT_EQ(s.pose_corrections_rejected, 0u);
  EXPECT_EQ(s.commands_rejected, 0u);
  EXPECT_EQ(app::app_status().rx_rejected, 0u);
}

TEST(LinkFirmware, OdometryFollowsFirmwareAndSurvivesReset) {
  Loop l("none");
  l.run(1.0);
  l.run(3.0, l.counts_for_0_3_m_s());
  l.run(0.5);  // stop
  const mapping::Pose2 p = l.core.fused_pose();
  const int32_t fw_x_mm = app::app_status().x_mm;
  EXPECT_GT(fw_x_mm, 500);
  EXPECT_NEAR(p.x_m, fw_x_mm / 1000.0, 0.01);  // no IMU: the fused pose is the odometry
  EXPECT_NEAR(l.core.distance_m(), fw_x_mm / 1000.0, 0.02);
  // Board reset: the firmware restarts at its origin; the bridge keeps its pose and puts the
  // firmware back where it was.
  l.boot();
  l.run(1.0);
  EXPECT_EQ(l.core.stats().board_resets, 1u);
  EXPECT_TRUE(l.core.linked());
  EXPECT_NEAR(l.core.fused_pose().x_m, p.x_m, 0.01);
  EXPECT_NEAR(app::app_status().x_mm / 1000.0, p.x_m, 0.01);  // re-registered
  EXPECT_EQ(app::app_status().robot_mode, static_cast<uint8_t>(proto::RobotMode::Explore));
}

TEST(LinkFirmware, StripsFromScrollingAreAcked) {
  Loop l("none");
  l.run(1.0);
  // Drive far enough for the 96-cell window to scroll; strips are only sent for observed cells,
  // and with every sonar timing out only the free no-echo rays are observed.
  l.run(20.0, l.counts_for_0_3_m_s());
  const LinkStats& s = l.core.stats();
  std::printf("%s\n", l.core.stats_line().c_str());
  EXPECT_EQ(s.strips_received, s.strips_acked);
  EXPECT_GT(s.strips_applied, 50u);
  EXPECT_EQ(s.strips_missing, 0u);
  EXPECT_EQ(s.strips_dropped_by_firmware, 0u);
  EXPECT_EQ(s.resyncs, 0u);
}

TEST(LinkFirmware, FrontierExplorerSendsWaypointsInGoalMode) {
  Loop l("frontier");
  l.run(5.0);  // warm-up 2 s, then one plan per second; no-echo rays clear 2 m around the robot
  EXPECT_EQ(app::app_status().robot_mode, static_cast<uint8_t>(proto::RobotMode::Goal));
  EXPECT_GE(l.core.stats().plans, 2u);
  EXPECT_GE(l.core.stats().waypoint_messages, 1u);
  EXPECT_GE(app::app_status().waypoint_count, 1u);  // the firmware took the path
  EXPECT_EQ(l.core.stats().commands_rejected, 0u);
  EXPECT_FALSE(l.core.exploration_done());
}

// The --pty path end to end: the firmware's UART is a pseudo-terminal master (paced in real time,
// as the simulator's --pty mode does) and the real handymap-bridge binary opens the slave.
TEST(LinkFirmware, RealBridgeBinaryOverPty) {
  const std::string bin = std::string(HM_BIN_DIR) + "/handymap-bridge";
  if (!std::filesystem::exists(bin)) GTEST_SKIP() << bin << " not built";
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(grantpt(master), 0);
  ASSERT_EQ(unlockpt(master), 0);
  fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
  // Raw from the start (as the simulator must do): otherwise the slave's default line discipline
  // echoes the firmware's bytes back and maps CR to LF until the bridge opens it.
  termios tio{};
  ASSERT_EQ(tcgetattr(master, &tio), 0);
  cfmakeraw(&tio);
  ASSERT_EQ(tcsetattr(master, TCSANOW, &tio), 0);
  const std::string slave = ptsname(master);
  const std::string out = ::testing::TempDir() + "link_pty_e2e";
  std::filesystem::remove_all(out);

  sim::SimBoard& b = sim::SimBoard::instance();
  b.reset();
  app::app_init(b.time_us(), app::BootInfo{1, 0});
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    dup2(devnull, 2);
    execl(bin.c_str(), bin.c_str(), "--port", slave.c_str(), "--explore", "none", "--out",
          out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto start = std::chrono::steady_clock::now();
  uint32_t fw_ms = 0;
  bool link_seen = false;
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(4)) {
    const auto elapsed_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                                std::chrono::steady_clock::now() - start)
                                .count();
    while (fw_ms < static_cast<uint32_t>(elapsed_ms)) {
      uint8_t buf[256];
      const ssize_t n = ::read(master, buf, sizeof(buf));
      if (n > 0) b.push_rx(buf, static_cast<size_t>(n));
      b.advance_us(1000);
      app::app_step(b.time_us());
      ++fw_ms;
      const std::vector<uint8_t> tx = b.take_tx();
      if (!tx.empty()) {
        ASSERT_EQ(::write(master, tx.data(), tx.size()), static_cast<ssize_t>(tx.size()));
      }
    }
    link_seen = link_seen || (fw_ms > 2000 && app::app_status().link_up);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_TRUE(link_seen);
  EXPECT_TRUE(app::app_status().link_up);  // pings kept it alive
  EXPECT_EQ(app::app_status().robot_mode, static_cast<uint8_t>(proto::RobotMode::Explore));
  EXPECT_EQ(app::app_status().rx_rejected, 0u);
  kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ::close(master);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  std::ifstream f(out + "/report.json");
  ASSERT_TRUE(f.good());
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_EQ(j["linked"], true);
  EXPECT_GT(j["link"]["telemetry"].get<int>(), 15);  // 10 Hz minus the bridge's start-up
  EXPECT_EQ(j["link"]["resyncs"], 0);
  EXPECT_EQ(j["link"]["crc_errors"], 0);
  EXPECT_GT(j["link"]["pose_corrections_applied"].get<int>(), 2);
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace hm::link
