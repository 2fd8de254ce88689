// What the firmware's UART can be connected to in a run: the bridge in-process (BridgeCore fed
// with simulated IMU samples), a pseudo-terminal for the real handymap-bridge, or a scripted
// command stream (demos: mode + waypoints + keepalive pings).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hm/bridge/fusion/imu.hpp"
#include "hm/bridge/link/bridge_core.hpp"
#include "hm/proto/frame.hpp"
#include "hm/proto/messages.hpp"
#include "hm/sim/firmware_target.hpp"
#include "hm/sim/uart_wire.hpp"

namespace hm::sim {

/// The bridge's protocol engine in-process; IMU samples from the runner.
class BridgePeer final : public LinkPeer {
 public:
  /// cfg: bridge tuning (explore, map resolution, log sink). Throws std::invalid_argument for an
  /// unknown cfg.explore.
  explicit BridgePeer(link::BridgeConfig cfg);
  void from_firmware(const uint8_t* data, size_t n, double now_s) override;
  void to_firmware(double now_s, std::vector<uint8_t>& out) override;
  /// Queues an IMU sample (stamped in simulated time) for the EKF.
  void push_imu(const ImuRecord& r);
  link::BridgeCore& core() { return *core_; }
  const link::BridgeCore& core() const { return *core_; }

 private:
  fusion::SimulatedImu imu_;
  std::unique_ptr<link::BridgeCore> core_;
};

/// A scripted bridge for demos: sends Mode and Waypoints once, then a Ping every 250 ms so the
/// firmware's link watchdog stays satisfied. Firmware output is discarded.
class CommandPeer final : public LinkPeer {
 public:
  /// mode: proto::RobotMode; points: waypoints in the firmware's frame (mm), at most 8.
  CommandPeer(proto::RobotMode mode, std::vector<proto::Waypoint> points);
  void from_firmware(const uint8_t* data, size_t n, double now_s) override;
  void to_firmware(double now_s, std::vector<uint8_t>& out) override;

 private:
  template <typename M>
  void send(const M& m, std::vector<uint8_t>& out);
  proto::RobotMode mode_;
  std::vector<proto::Waypoint> points_;
  proto::FrameEncoder enc_;
  bool sent_ = false;
  double next_ping_s_ = 0.0;
  uint32_t token_ = 0;
};

/// The firmware UART as a pseudo-terminal (the master side; handymap-bridge opens the slave).
class PtyPeer final : public LinkPeer {
 public:
  /// Opens a pty pair in raw mode; with a non-empty link_path makes it a symlink to the slave
  /// (an existing symlink there is replaced; any other file is an error). Throws
  /// std::runtime_error with the failing call and errno text.
  explicit PtyPeer(const std::string& link_path);
  ~PtyPeer() override;
  PtyPeer(const PtyPeer&) = delete;
  PtyPeer& operator=(const PtyPeer&) = delete;
  void from_firmware(const uint8_t* data, size_t n, double now_s) override;
  void to_firmware(double now_s, std::vector<uint8_t>& out) override;
  /// The slave device path (/dev/pts/N).
  const std::string& slave_path() const { return slave_; }
  uint64_t bytes_dropped() const { return dropped_; }

 private:
  int fd_ = -1;
  std::string slave_;
  std::string link_;
  std::vector<uint8_t> pending_;
  uint64_t dropped_ = 0;
};

}  // namespace hm::sim
