// Byte transports: in-memory pipe, serial port (libserialport + termios fallback), reconnection.
#include "hm/bridge/link/transport.hpp"

#include <fcntl.h>
#include <libserialport.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace hm::link {

// ---------------------------------------------------------------- in-memory pipe

Status PipeEnd::read(uint8_t* buf, size_t cap_bytes, size_t* got_bytes) {
  *got_bytes = 0;
  if (*broken_) {
    error_ = "pipe broken";
    return Status::Invalid;
  }
  while (*got_bytes < cap_bytes && !in_->empty()) {
    buf[(*got_bytes)++] = in_->front();
    in_->pop_front();
  }
  return Status::Ok;
}

Status PipeEnd::write(const uint8_t* buf, size_t n_bytes, size_t* sent_bytes) {
  *sent_bytes = 0;
  if (*broken_) {
    error_ = "pipe broken";
    return Status::Invalid;
  }
  out_->insert(out_->end(), buf, buf + n_bytes);
  *sent_bytes = n_bytes;
  return Status::Ok;
}

MemoryPipe::MemoryPipe() {
  a_.in_ = &ba_;
  a_.out_ = &ab_;
  a_.broken_ = &broken_;
  b_.in_ = &ab_;
  b_.out_ = &ba_;
  b_.broken_ = &broken_;
}

void MemoryPipe::set_broken(bool broken) {
  broken_ = broken;
  if (broken) {
    ab_.clear();
    ba_.clear();
  }
}

// ---------------------------------------------------------------- baud rates, listing

const std::vector<int>& supported_baud_rates() {
  static const std::vector<int> kRates = {1200,   2400,   4800,   9600,   19200,  38400,  57600,
                                          115200, 230400, 460800, 500000, 576000, 921600, 1000000};
  return kRates;
}

std::string supported_baud_list() {
  std::string s;
  for (int r : supported_baud_rates()) {
    if (!s.empty()) s += ", ";
    s += std::to_string(r);
  }
  return s;
}

std::string check_baud(int baud) {
  for (int r : supported_baud_rates()) {
    if (r == baud) return "";
  }
  return "unsupported baud rate " + std::to_string(baud) + " (supported: " + supported_baud_list() +
         ")";
}

std::vector<PortInfo> list_serial_ports(std::string* error) {
  std::vector<PortInfo> out;
  sp_port** ports = nullptr;
  if (sp_list_ports(&ports) != SP_OK) {
    char* msg = sp_last_error_message();
    *error = std::string("cannot list serial ports: ") + (msg != nullptr ? msg : "unknown error");
    sp_free_error_message(msg);
    return out;
  }
  for (size_t i = 0; ports[i] != nullptr; ++i) {
    PortInfo p;
    const char* name = sp_get_port_name(ports[i]);
    const char* desc = sp_get_port_description(ports[i]);
    p.path = name != nullptr ? name : "";
    p.description = desc != nullptr ? desc : "";
    switch (sp_get_port_transport(ports[i])) {
      case SP_TRANSPORT_USB:
        p.transport = "usb";
        break;
      case SP_TRANSPORT_NATIVE:
        p.transport = "native";
        break;
      case SP_TRANSPORT_BLUETOOTH:
        p.transport = "bluetooth";
        break;
      default:
        p.transport = "unknown";
        break;
    }
    out.push_back(p);
  }
  sp_free_port_list(ports);
  return out;
}

// ---------------------------------------------------------------- serial port

namespace {

speed_t termios_speed(int baud) {
  switch (baud) {
    case 1200:
      return B1200;
    case 2400:
      return B2400;
    case 4800:
      return B4800;
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    case 576000:
      return B576000;
    case 921600:
      return B921600;
    default:
      return B1000000;
  }
}

}  // namespace

SerialTransport::~SerialTransport() {
  close();
}

Status SerialTransport::fail(SerialError kind, const std::string& what) {
  close();
  kind_ = kind;
  error_ = "serial port " + path_ + ": " + what;
  return kind == SerialError::Busy ? Status::Busy : Status::Invalid;
}

Status SerialTransport::fail_errno(int err, const std::string& doing) {
  switch (err) {
    case ENOENT:
    case ENODEV:
    case ENXIO:
      return fail(SerialError::NotFound, "not found");
    case EBUSY:
    case EWOULDBLOCK:
      return fail(SerialError::Busy, "busy (another program has it open)");
    case EACCES:
    case EPERM:
      return fail(
          SerialError::PermissionDenied,
          "permission denied (add your user to the 'dialout' group, or check the node's mode)");
    default:
      return fail(SerialError::Io, doing + " failed: " + std::strerror(err));
  }
}

int SerialTransport::handle() const {
  if (fd_ >= 0) return fd_;
  int fd = -1;
  if (sp_ != nullptr && sp_get_port_handle(sp_, &fd) == SP_OK) return fd;
  return -1;
}

Status SerialTransport::open(const std::string& path, int baud) {
  close();
  path_ = path;
  kind_ = SerialError::None;
  error_.clear();
  const std::string baud_error = check_baud(baud);
  if (!baud_error.empty()) return fail(SerialError::UnsupportedBaud, baud_error);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return fail_errno(errno, "stat");
  if (!S_ISCHR(st.st_mode)) return fail(SerialError::NotASerialPort, "not a character device");

  if (sp_get_port_by_name(path.c_str(), &sp_) == SP_OK) {
    if (sp_open(sp_, SP_MODE_READ_WRITE) != SP_OK) {
      const int err = sp_last_error_code();
      sp_free_port(sp_);
      sp_ = nullptr;
      return fail_errno(err, "open");
    }
    if (sp_set_baudrate(sp_, baud) != SP_OK || sp_set_bits(sp_, 8) != SP_OK ||
        sp_set_parity(sp_, SP_PARITY_NONE) != SP_OK || sp_set_stopbits(sp_, 1) != SP_OK ||
        sp_set_flowcontrol(sp_, SP_FLOWCONTROL_NONE) != SP_OK) {
      char* msg = sp_last_error_message();
      const std::string m = msg != nullptr ? msg : "unknown error";
      sp_free_error_message(msg);
      return fail(SerialError::Io, "cannot set " + std::to_string(baud) + " 8N1: " + m);
    }
  } else {
    sp_ = nullptr;
    // No sysfs tty entry (a pseudo-terminal): the same settings through termios.
    fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) return fail_errno(errno, "open");
    termios tio{};
    if (::tcgetattr(fd_, &tio) != 0) {
      if (errno == ENOTTY || errno == EINVAL)
        return fail(SerialError::NotASerialPort, "not a terminal device");
      return fail_errno(errno, "tcgetattr");
    }
    ::cfmakeraw(&tio);
    tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
    tio.c_cflag |= static_cast<tcflag_t>(CS8 | CLOCAL | CREAD);
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    ::cfsetispeed(&tio, termios_speed(baud));
    ::cfsetospeed(&tio, termios_speed(baud));
    if (::tcsetattr(fd_, TCSANOW, &tio) != 0) return fail_errno(errno, "tcsetattr");
  }
  // Bytes that arrived before the port was raw went through the default line discipline (CR/LF
  // mapping): drop them; the handshake (HelloRequest) recovers whatever they held.
  if (sp_ != nullptr) {
    (void)sp_flush(sp_, SP_BUF_INPUT);
  } else {
    (void)::tcflush(fd_, TCIFLUSH);
  }
  // Exclusive use: a second bridge (flock) or any other non-root opener (TIOCEXCL) gets "busy".
  const int fd = handle();
  if (fd >= 0) {
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) return fail_errno(errno, "lock");
    (void)::ioctl(fd, TIOCEXCL);
  }
  return Status::Ok;
}

void SerialTransport::close() {
  if (sp_ != nullptr) {
    sp_close(sp_);
    sp_free_port(sp_);
    sp_ = nullptr;
  }
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

Status SerialTransport::read(uint8_t* buf, size_t cap_bytes, size_t* got_bytes) {
  *got_bytes = 0;
  if (!is_open()) {
    kind_ = SerialError::Io;
    error_ = "serial port " + path_ + ": not open";
    return Status::Invalid;
  }
  if (sp_ != nullptr) {
    const sp_return r = sp_nonblocking_read(sp_, buf, cap_bytes);
    if (r < 0) {
      const int err = r == SP_ERR_FAIL ? sp_last_error_code() : EIO;
      return fail_errno(err == EAGAIN ? EIO : err, "read");
    }
    if (r == 0 && hung_up()) return fail(SerialError::Io, "device vanished");
    *got_bytes = static_cast<size_t>(r);
    return Status::Ok;
  }
  const ssize_t n = ::read(fd_, buf, cap_bytes);
  if (n < 0) {
    if (errno == EAGAIN || errno == EINTR) return Status::Ok;
    return fail_errno(errno, "read");
  }
  if (n == 0 && hung_up()) return fail(SerialError::Io, "device vanished");
  *got_bytes = static_cast<size_t>(n);
  return Status::Ok;
}

bool SerialTransport::hung_up() const {
  // A non-blocking raw read of 0 bytes means "nothing yet" or, after a cable pull / the pty's
  // master closing, a hang-up: poll() tells them apart; the node vanishing counts too.
  pollfd p{handle(), POLLIN, 0};
  if (::poll(&p, 1, 0) == 1 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) return true;
  struct stat st {};
  return ::stat(path_.c_str(), &st) != 0;
}

Status SerialTransport::write(const uint8_t* buf, size_t n_bytes, size_t* sent_bytes) {
  *sent_bytes = 0;
  if (!is_open()) {
    kind_ = SerialError::Io;
    error_ = "serial port " + path_ + ": not open";
    return Status::Invalid;
  }
  if (n_bytes == 0) return Status::Ok;
  if (sp_ != nullptr) {
    const sp_return r = sp_nonblocking_write(sp_, buf, n_bytes);
    if (r < 0) return fail_errno(r == SP_ERR_FAIL ? sp_last_error_code() : EIO, "write");
    *sent_bytes = static_cast<size_t>(r);
    return Status::Ok;
  }
  const ssize_t n = ::write(fd_, buf, n_bytes);
  if (n < 0) {
    if (errno == EAGAIN || errno == EINTR) return Status::Ok;
    return fail_errno(errno, "write");
  }
  *sent_bytes = static_cast<size_t>(n);
  return Status::Ok;
}

// ---------------------------------------------------------------- reconnecting port

ReconnectingSerial::ReconnectingSerial(std::string path, int baud, double initial_backoff_s,
                                       double max_backoff_s)
    : path_(std::move(path)),
      baud_(baud),
      initial_backoff_s_(initial_backoff_s),
      max_backoff_s_(max_backoff_s),
      backoff_s_(initial_backoff_s) {}

Status ReconnectingSerial::open() {
  return port_.open(path_, baud_);
}

void ReconnectingSerial::drop(double now_s) {
  port_.close();
  if (!lost_) ++disconnects_;
  lost_ = true;
  backoff_s_ = initial_backoff_s_;
  next_try_s_ = now_s + backoff_s_;
}

bool ReconnectingSerial::service(double now_s) {
  last_now_s_ = now_s;
  if (!lost_ || now_s < next_try_s_) return false;
  if (port_.open(path_, baud_) == Status::Ok) {
    lost_ = false;
    ++reopens_;
    return true;
  }
  backoff_s_ = backoff_s_ * 2.0 > max_backoff_s_ ? max_backoff_s_ : backoff_s_ * 2.0;
  next_try_s_ = now_s + backoff_s_;
  return false;
}

Status ReconnectingSerial::read(uint8_t* buf, size_t cap_bytes, size_t* got_bytes) {
  *got_bytes = 0;
  if (lost_) return Status::Ok;
  if (port_.read(buf, cap_bytes, got_bytes) != Status::Ok) drop(last_now_s_);
  return Status::Ok;
}

Status ReconnectingSerial::write(const uint8_t* buf, size_t n_bytes, size_t* sent_bytes) {
  *sent_bytes = 0;
  if (lost_) return Status::Ok;
  if (port_.write(buf, n_bytes, sent_bytes) != Status::Ok) drop(last_now_s_);
  return Status::Ok;
}

}  // namespace hm::link
