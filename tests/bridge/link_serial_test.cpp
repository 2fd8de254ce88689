// Serial transport: error messages, baud validation, and a pseudo-terminal opened by
// SerialTransport carrying bytes both ways (the path the simulator's --pty mode uses), including
// a cable pull and reopen, and the handymap-bridge binary exporting on SIGINT.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "hm/bridge/link/bridge_core.hpp"
#include "hm/bridge/link/transport.hpp"
#include "link_test_util.hpp"

namespace hm::link {
namespace {

using testing::FakeFirmware;
using testing::of_type;
using testing::parse_frames;

/// A pseudo-terminal pair: master fd (non-blocking) and the slave's path.
struct Pty {
  Pty() {
    master = posix_openpt(O_RDWR | O_NOCTTY);
    if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0) return;
    slave = ptsname(master);
    fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
  }
  ~Pty() { close_master(); }
  void close_master() {
    if (master >= 0) ::close(master);
    master = -1;
  }
  /// Reads from the master for up to timeout_s until at least want bytes arrived.
  std::vector<uint8_t> read_master(size_t want, double timeout_s = 2.0) {
    std::vector<uint8_t> out;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (out.size() < want && std::chrono::steady_clock::now() < end) {
      uint8_t buf[512];
      const ssize_t n = ::read(master, buf, sizeof(buf));
      if (n > 0) {
        out.insert(out.end(), buf, buf + n);
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    }
    return out;
  }
  int master = -1;
  std::string slave;
};

std::vector<uint8_t> read_transport(ByteTransport& t, size_t want, double timeout_s = 2.0) {
  std::vector<uint8_t> out;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (out.size() < want && std::chrono::steady_clock::now() < end) {
    uint8_t buf[512];
    size_t n = 0;
    if (t.read(buf, sizeof(buf), &n) != Status::Ok) break;
    out.insert(out.end(), buf, buf + n);
    if (n == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return out;
}

TEST(LinkSerial, MissingPortIsNotFound) {
  SerialTransport t;
  EXPECT_EQ(t.open("/dev/does-not-exist", 115200), Status::Invalid);
  EXPECT_EQ(t.error_kind(), SerialError::NotFound);
  EXPECT_EQ(t.last_error(), "serial port /dev/does-not-exist: not found");
  EXPECT_FALSE(t.is_open());
}

TEST(LinkSerial, UnsupportedBaudListsTheSupportedRates) {
  SerialTransport t;
  EXPECT_EQ(t.open("/dev/does-not-exist", 12345), Status::Invalid);  // checked before the path
  EXPECT_EQ(t.error_kind(), SerialError::UnsupportedBaud);
  EXPECT_EQ(t.last_error(),
            "serial port /dev/does-not-exist: unsupported baud rate 12345 (supported: 1200, 2400, "
            "4800, 9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 576000, 921600, "
            "1000000)");
  EXPECT_EQ(check_baud(115200), "");
  EXPECT_EQ(check_baud(0).rfind("unsupported baud rate 0 (supported: 1200, ", 0), 0u);
}

TEST(LinkSerial, RegularFileIsNotASerialPort) {
  const std::string path = ::testing::TempDir() + "link_not_a_port";
  {
    FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fclose(f);
  }
  SerialTransport t;
  EXPECT_EQ(t.open(path, 115200), Status::Invalid);
  EXPECT_EQ(t.error_kind(), SerialError::NotASerialPort);
  EXPECT_EQ(t.last_error(), "serial port " + path + ": not a character device");
}

TEST(LinkSerial, PtyCarriesBytesBothWays) {
  Pty pty;
  ASSERT_FALSE(pty.slave.empty());
  SerialTransport t;
  ASSERT_EQ(t.open(pty.slave, 115200), Status::Ok) << t.last_error();
  EXPECT_TRUE(t.uses_termios_fallback());  // libserialport 0.1.1 has no sysfs entry for a pty
  std::vector<uint8_t> sent(300);
  for (size_t i = 0; i < sent.size(); ++i)
    sent[i] = static_cast<uint8_t>(i * 7);  // includes 0x00, 0x0d
  ASSERT_EQ(::write(pty.master, sent.data(), sent.size()), static_cast<ssize_t>(sent.size()));
  EXPECT_EQ(read_transport(t, sent.size()), sent);  // raw mode: no CR/LF or echo mangling
  size_t n = 0;
  ASSERT_EQ(t.write(sent.data(), sent.size(), &n), Status::Ok);
  EXPECT_EQ(n, sent.size());
  EXPECT_EQ(pty.read_master(sent.size()), sent);
}

TEST(LinkSerial, SecondOpenIsBusy) {
  Pty pty;
  ASSERT_FALSE(pty.slave.empty());
  SerialTransport a;
  SerialTransport b;
  ASSERT_EQ(a.open(pty.slave, 115200), Status::Ok);
  EXPECT_EQ(b.open(pty.slave, 115200), Status::Busy);
  EXPECT_EQ(b.error_kind(), SerialError::Busy);
  EXPECT_EQ(b.last_error(), "serial port " + pty.slave + ": busy (another program has it open)");
}

TEST(LinkSerial, PermissionDeniedIsNamed) {
  // The pty slave is mode 0600 (or 0620) and owned by us; a child that drops to another user
  // (when we are root) or a chmod 000 (when we are not) makes open() fail with EACCES.
  Pty pty;
  ASSERT_FALSE(pty.slave.empty());
  if (geteuid() != 0) {
    ASSERT_EQ(chmod(pty.slave.c_str(), 0), 0);
  }
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(2);
    SerialTransport t;
    const Status st = t.open(pty.slave, 115200);
    const std::string msg = t.last_error();
    if (::write(fds[1], msg.data(), msg.size()) < 0) _exit(3);
    _exit(st == Status::Invalid && t.error_kind() == SerialError::PermissionDenied ? 0 : 1);
  }
  ::close(fds[1]);
  std::string msg;
  char buf[256];
  ssize_t n = 0;
  while ((n = ::read(fds[0], buf, sizeof(buf))) > 0) msg.append(buf, static_cast<size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 2) GTEST_SKIP() << "cannot drop privileges";
  EXPECT_EQ(WEXITSTATUS(status), 0) << msg;
  EXPECT_EQ(msg, "serial port " + pty.slave +
                     ": permission denied (add your user to the 'dialout' group, or check the "
                     "node's mode)");
}

TEST(LinkSerial, BridgeCoreHandshakesOverPty) {
  Pty pty;
  ASSERT_FALSE(pty.slave.empty());
  SerialTransport t;
  ASSERT_EQ(t.open(pty.slave, 115200), Status::Ok);
  BridgeConfig cfg;
  cfg.explore = "none";
  cfg.stats_log_period_s = 0.0;
  BridgeCore core(cfg);
  FakeFirmware fw;
  const std::vector<uint8_t> hello = fw.frame(FakeFirmware::hello());
  ASSERT_EQ(::write(pty.master, hello.data(), hello.size()), static_cast<ssize_t>(hello.size()));
  const std::vector<uint8_t> rx = read_transport(t, hello.size());
  core.on_bytes(rx.data(), rx.size(), 0.0);
  ASSERT_TRUE(core.linked());
  std::vector<uint8_t> tx;
  core.poll(0.0, tx);
  size_t n = 0;
  ASSERT_EQ(t.write(tx.data(), tx.size(), &n), Status::Ok);
  ASSERT_EQ(n, tx.size());
  const auto frames = parse_frames(pty.read_master(tx.size()));
  EXPECT_EQ(of_type(frames, proto::MsgType::Mode).size(), 1u);
  EXPECT_EQ(of_type(frames, proto::MsgType::Ping).size(), 1u);
}

TEST(LinkSerial, ReconnectsAfterCablePull) {
  // A stable name for the port (like the simulator's --pty-link), repointed to a new pty after
  // the first one vanished.
  const std::string link = ::testing::TempDir() + "link_reconnect_tty";
  std::filesystem::remove(link);
  auto first = std::make_unique<Pty>();
  ASSERT_FALSE(first->slave.empty());
  std::filesystem::create_symlink(first->slave, link);
  ReconnectingSerial port(link, 115200, 0.01, 0.04);
  ASSERT_EQ(port.open(), Status::Ok) << port.last_error();
  ASSERT_TRUE(port.connected());

  first.reset();  // cable pulled: the slave reads EIO
  double now = 0.0;
  uint8_t buf[64];
  size_t n = 0;
  for (int i = 0; i < 50 && port.connected(); ++i) {
    EXPECT_EQ(port.service(now), false);
    EXPECT_EQ(port.read(buf, sizeof(buf), &n), Status::Ok);  // never an error to the caller
    now += 0.001;
  }
  ASSERT_FALSE(port.connected());
  EXPECT_EQ(port.disconnects(), 1u);

  // While the device is gone, retries back off (0.01, 0.02, 0.04, 0.04 ... s) and fail.
  int reopened = 0;
  for (int i = 0; i < 100; ++i) reopened += port.service(now += 0.001) ? 1 : 0;
  EXPECT_EQ(reopened, 0);

  Pty second;
  ASSERT_FALSE(second.slave.empty());
  std::filesystem::remove(link);
  std::filesystem::create_symlink(second.slave, link);
  for (int i = 0; i < 100 && reopened == 0; ++i) reopened += port.service(now += 0.001) ? 1 : 0;
  EXPECT_EQ(reopened, 1);
  EXPECT_TRUE(port.connected());
  EXPECT_EQ(port.reopens(), 1u);
  const uint8_t msg[2] = {0x42, 0x43};
  ASSERT_EQ(::write(second.master, msg, 2), 2);
  const std::vector<uint8_t> got = read_transport(port, 2);
  EXPECT_EQ(got, std::vector<uint8_t>({0x42, 0x43}));
  std::filesystem::remove(link);
}

TEST(LinkSerial, BinaryExportsOnDemandAndOnSigint) {
  const std::string bin = std::string(HM_BIN_DIR) + "/handymap-bridge";
  if (!std::filesystem::exists(bin)) GTEST_SKIP() << bin << " not built";
  Pty pty;
  ASSERT_FALSE(pty.slave.empty());
  const std::string out = ::testing::TempDir() + "link_sigint_out";
  std::filesystem::remove_all(out);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    dup2(devnull, 2);
    execl(bin.c_str(), bin.c_str(), "--port", pty.slave.c_str(), "--explore", "none", "--out",
          out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // The bridge asks for a Hello on the line as soon as it runs.
  const auto frames = parse_frames(pty.read_master(12, 5.0));
  EXPECT_GE(of_type(frames, proto::MsgType::HelloRequest).size(), 1u);
  // Export on demand: SIGUSR1 writes the files and the bridge keeps running.
  kill(pid, SIGUSR1);
  for (int i = 0; i < 500 && !std::filesystem::exists(out + "/report.json"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(std::filesystem::exists(out + "/report.json"));
  EXPECT_EQ(waitpid(pid, nullptr, WNOHANG), 0);  // still running
  std::filesystem::remove_all(out);
  kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  for (const char* f :
       {"map.pgm", "map.yaml", "map.png", "counts.pgm", "cells.csv", "report.json"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  }
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace hm::link
