// Link peers of the runner (see peers.hpp).
#include "hm/sim/peers.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace hm::sim {

// ------------------------------------------------------------------ BridgePeer

BridgePeer::BridgePeer(link::BridgeConfig cfg)
    : core_(std::make_unique<link::BridgeCore>(std::move(cfg), &imu_)) {}

void BridgePeer::from_firmware(const uint8_t* data, size_t n, double now_s) {
  core_->on_bytes(data, n, now_s);
}

void BridgePeer::to_firmware(double now_s, std::vector<uint8_t>& out) {
  core_->poll(now_s, out);
}

void BridgePeer::push_imu(const ImuRecord& r) {
  fusion::ImuSample s;
  s.time_s = static_cast<double>(r.t_us) * 1e-6;
  s.gyro_z_rad_s = r.gyro_z_rad_s;
  s.accel_x_m_s2 = r.accel_x_m_s2;
  s.accel_y_m_s2 = r.accel_y_m_s2;
  s.has_mag = r.has_mag;
  s.mag_x_ut = r.mag_x_ut;
  s.mag_y_ut = r.mag_y_ut;
  imu_.push(s);
}

// ------------------------------------------------------------------ CommandPeer

CommandPeer::CommandPeer(proto::RobotMode mode, std::vector<proto::Waypoint> points)
    : mode_(mode), points_(std::move(points)) {
  if (points_.size() > proto::Waypoints::kMaxPoints) points_.resize(proto::Waypoints::kMaxPoints);
}

template <typename M>
void CommandPeer::send(const M& m, std::vector<uint8_t>& out) {
  uint8_t buf[proto::kMaxWireFrameBytes];
  size_t n = 0;
  if (enc_.encode(m, buf, sizeof(buf), &n) == Status::Ok) out.insert(out.end(), buf, buf + n);
}

void CommandPeer::from_firmware(const uint8_t*, size_t, double) {}

void CommandPeer::to_firmware(double now_s, std::vector<uint8_t>& out) {
  if (!sent_ && now_s >= 0.05) {
    proto::Mode m;
    m.mode = static_cast<uint8_t>(mode_);
    send(m, out);
    if (!points_.empty()) {
      proto::Waypoints w{};
      w.flags = 0;
      w.count = static_cast<uint8_t>(points_.size());
      for (size_t i = 0; i < points_.size(); ++i) w.points[i] = points_[i];
      send(w, out);
    }
    sent_ = true;
  }
  if (now_s >= next_ping_s_) {
    proto::Ping p;
    p.token = ++token_;
    send(p, out);
    next_ping_s_ = now_s + 0.25;
  }
}

// ------------------------------------------------------------------ PtyPeer

namespace {
std::runtime_error sys_error(const std::string& what) {
  return std::runtime_error(what + ": " + std::strerror(errno));
}
}  // namespace

PtyPeer::PtyPeer(const std::string& link_path) : link_(link_path) {
  fd_ = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (fd_ < 0) throw sys_error("posix_openpt");
  if (::grantpt(fd_) != 0 || ::unlockpt(fd_) != 0) {
    const std::runtime_error e = sys_error("grantpt/unlockpt");
    ::close(fd_);
    throw e;
  }
  const char* name = ::ptsname(fd_);
  if (name == nullptr) {
    const std::runtime_error e = sys_error("ptsname");
    ::close(fd_);
    throw e;
  }
  slave_ = name;
  termios t{};
  if (::tcgetattr(fd_, &t) == 0) {
    ::cfmakeraw(&t);
    ::cfsetispeed(&t, B115200);
    ::cfsetospeed(&t, B115200);
    ::tcsetattr(fd_, TCSANOW, &t);
  }
  const int flags = ::fcntl(fd_, F_GETFL);
  ::fcntl(fd_, F_SETFL, flags | O_NONBLOCK);
  if (!link_.empty()) {
    struct stat st {};
    if (::lstat(link_.c_str(), &st) == 0) {
      if (!S_ISLNK(st.st_mode)) {
        ::close(fd_);
        throw std::runtime_error(link_ + ": exists and is not a symbolic link (not replaced)");
      }
      ::unlink(link_.c_str());
    }
    if (::symlink(slave_.c_str(), link_.c_str()) != 0) {
      const std::runtime_error e = sys_error(link_ + ": cannot create symbolic link");
      ::close(fd_);
      throw e;
    }
  }
}

PtyPeer::~PtyPeer() {
  if (!link_.empty()) ::unlink(link_.c_str());
  if (fd_ >= 0) ::close(fd_);
}

void PtyPeer::from_firmware(const uint8_t* data, size_t n, double) {
  pending_.insert(pending_.end(), data, data + n);
  while (!pending_.empty()) {
    const ssize_t w = ::write(fd_, pending_.data(), pending_.size());
    if (w <= 0) break;  // EAGAIN (nobody reading) or EIO (slave closed): keep for later
    pending_.erase(pending_.begin(), pending_.begin() + w);
  }
  // A wire drops what nobody listens to: keep at most one second of traffic.
  if (pending_.size() > kUartBytesPerS) {
    const size_t drop = pending_.size() - kUartBytesPerS;
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(drop));
    dropped_ += drop;
  }
}

void PtyPeer::to_firmware(double, std::vector<uint8_t>& out) {
  uint8_t buf[512];
  for (;;) {
    const ssize_t r = ::read(fd_, buf, sizeof(buf));
    if (r <= 0) break;  // EAGAIN: nothing; EIO: no slave open yet (or it closed)
    out.insert(out.end(), buf, buf + r);
  }
}

}  // namespace hm::sim

// Rationale
// - The pty is set raw (no echo, no line editing, 8-bit clean) from the master side; the bridge
//   sets the same through its termios fallback when it opens the slave. Reads return EIO while no
//   process holds the slave, which is the normal state before handymap-bridge starts.
