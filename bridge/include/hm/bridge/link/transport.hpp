/// @file
/// Byte transports between the bridge and the firmware: the interface BridgeCore's drivers use,
/// an in-memory pipe (tests, the in-process simulator), a serial port (libserialport, with a
/// termios fallback for pseudo-terminals, which libserialport 0.1.1 refuses), and a reconnecting
/// serial port that reopens with exponential backoff after a cable pull.
#pragma once
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "hm/status.hpp"

struct sp_port;

namespace hm::link {

/// A non-blocking byte stream. Neither call ever waits.
class ByteTransport {
 public:
  virtual ~ByteTransport() = default;
  /// Copies up to cap_bytes received bytes into buf; *got_bytes = how many (0 when none is
  /// waiting). Returns Ok, or a failure status (the stream is broken; last_error() says why).
  virtual Status read(uint8_t* buf, size_t cap_bytes, size_t* got_bytes) = 0;
  /// Queues up to n_bytes of buf for sending; *sent_bytes = how many were taken (may be fewer
  /// than n_bytes when the OS buffer is full). Returns Ok or a failure status (last_error()).
  virtual Status write(const uint8_t* buf, size_t n_bytes, size_t* sent_bytes) = 0;
  /// Description of the last failure ("" when none).
  virtual const std::string& last_error() const = 0;
};

/// One end of an in-memory full-duplex pipe (see MemoryPipe). Unbounded; never fails unless the
/// pipe was broken with MemoryPipe::set_broken().
class PipeEnd final : public ByteTransport {
 public:
  Status read(uint8_t* buf, size_t cap_bytes, size_t* got_bytes) override;
  Status write(const uint8_t* buf, size_t n_bytes, size_t* sent_bytes) override;
  const std::string& last_error() const override { return error_; }
  /// Bytes waiting to be read at this end.
  size_t pending() const { return in_->size(); }

 private:
  friend class MemoryPipe;
  std::deque<uint8_t>* in_ = nullptr;
  std::deque<uint8_t>* out_ = nullptr;
  const bool* broken_ = nullptr;
  std::string error_;
};

/// Two connected PipeEnds: bytes written to a() are read from b() and vice versa.
class MemoryPipe {
 public:
  MemoryPipe();
  MemoryPipe(const MemoryPipe&) = delete;
  MemoryPipe& operator=(const MemoryPipe&) = delete;
  PipeEnd& a() { return a_; }
  PipeEnd& b() { return b_; }
  /// Breaks (true) or restores (false) the pipe: while broken both ends' calls fail with
  /// Status::Invalid and "pipe broken", and queued bytes are discarded.
  void set_broken(bool broken);

 private:
  std::deque<uint8_t> ab_;
  std::deque<uint8_t> ba_;
  bool broken_ = false;
  PipeEnd a_;
  PipeEnd b_;
};

/// Why opening or using a serial port failed.
enum class SerialError : uint8_t {
  None = 0,
  NotFound = 1,          ///< no such device node
  Busy = 2,              ///< another process holds the port
  PermissionDenied = 3,  ///< EACCES / EPERM
  UnsupportedBaud = 4,   ///< not in supported_baud_rates()
  NotASerialPort = 5,    ///< the path exists but is no terminal device
  Io = 6,                ///< configuration, read or write failure (e.g. the device vanished)
};

/// Standard baud rates the bridge accepts, ascending.
const std::vector<int>& supported_baud_rates();
/// "1200, 2400, ..., 1000000": the list above for error messages.
std::string supported_baud_list();
/// Empty when baud is supported, else "unsupported baud rate N (supported: ...)".
std::string check_baud(int baud);

/// One entry of list_serial_ports().
struct PortInfo {
  std::string path;         ///< e.g. /dev/ttyACM0
  std::string description;  ///< libserialport's description (USB product name, "ttyS0", ...)
  std::string transport;    ///< "usb", "native", "bluetooth" or "unknown"
};

/// Serial ports libserialport enumerates. On failure returns an empty list and sets *error.
std::vector<PortInfo> list_serial_ports(std::string* error);

/// A serial port opened 8N1, no flow control, non-blocking. Ports with a sysfs tty entry go through
/// libserialport; terminal devices libserialport 0.1.1 cannot describe (pseudo-terminals) through
/// termios directly, with the same settings.
class SerialTransport final : public ByteTransport {
 public:
  SerialTransport() = default;
  ~SerialTransport() override;
  SerialTransport(const SerialTransport&) = delete;
  SerialTransport& operator=(const SerialTransport&) = delete;

  /// Opens path at baud (bits/s, one of supported_baud_rates()) and takes an exclusive lock on
  /// it. Returns Ok; Invalid with error_kind() NotFound ("serial port P: not found"),
  /// PermissionDenied, UnsupportedBaud, NotASerialPort or Io; Busy when another process holds it.
  /// last_error() carries the full message naming the port.
  Status open(const std::string& path, int baud);
  /// Closes the port (no-op when closed).
  void close();
  bool is_open() const { return sp_ != nullptr || fd_ >= 0; }
  /// True when the port goes through the termios fallback (a pseudo-terminal).
  bool uses_termios_fallback() const { return fd_ >= 0 && sp_ == nullptr; }

  Status read(uint8_t* buf, size_t cap_bytes, size_t* got_bytes) override;
  Status write(const uint8_t* buf, size_t n_bytes, size_t* sent_bytes) override;
  const std::string& last_error() const override { return error_; }
  SerialError error_kind() const { return kind_; }
  const std::string& path() const { return path_; }

 private:
  Status fail(SerialError kind, const std::string& what);
  Status fail_errno(int err, const std::string& doing);
  int handle() const;
  bool hung_up() const;

  sp_port* sp_ = nullptr;
  int fd_ = -1;  ///< termios fallback descriptor
  std::string path_;
  std::string error_;
  SerialError kind_ = SerialError::None;
};

/// A SerialTransport that survives the device vanishing: after a read/write failure (or the
/// device node disappearing) it closes the port and retries open() every backoff period,
/// doubling from initial_backoff_s up to max_backoff_s. While closed, read() and write() return
/// Ok with nothing transferred (written bytes are dropped: the protocol resends what matters).
class ReconnectingSerial final : public ByteTransport {
 public:
  /// Remembers path, baud and the backoff limits (s, 0 < initial <= max).
  ReconnectingSerial(std::string path, int baud, double initial_backoff_s = 0.1,
                     double max_backoff_s = 5.0);
  /// First open; returns as SerialTransport::open (no retry: a wrong path fails at start).
  Status open();
  /// Retries the open when due at now_s (s, any monotonic clock). Returns true exactly once per
  /// successful reopen (the caller then restarts its handshake).
  bool service(double now_s);
  Status read(uint8_t* buf, size_t cap_bytes, size_t* got_bytes) override;
  Status write(const uint8_t* buf, size_t n_bytes, size_t* sent_bytes) override;
  const std::string& last_error() const override { return port_.last_error(); }
  bool connected() const { return port_.is_open(); }
  uint32_t disconnects() const { return disconnects_; }  ///< failures that closed the port
  uint32_t reopens() const { return reopens_; }          ///< successful reopens

 private:
  void drop(double now_s);

  SerialTransport port_;
  std::string path_;
  int baud_;
  double initial_backoff_s_;
  double max_backoff_s_;
  double backoff_s_;
  double next_try_s_ = 0.0;
  double last_now_s_ = 0.0;
  bool lost_ = false;
  uint32_t disconnects_ = 0;
  uint32_t reopens_ = 0;
};

}  // namespace hm::link
