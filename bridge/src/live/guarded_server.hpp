/// @file
/// GuardedServer: cpp-httplib's server with the limits a hostile client needs (private to hm_live).
/// cpp-httplib 0.11 reads any number of header lines (28 MB of headers cost its process 75 MB),
/// lets a client that sends a byte now and then hold a worker for ever, and queues any number of
/// accepted connections. Here every connection is read through GuardedStream: at most
/// max_request_bytes, and nothing after request_deadline_s from its accept; one request per
/// connection (Connection: close); and a connection accepted while max_pending connections already
/// wait for a worker is answered 503 at once and closed.
#pragma once
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <functional>

namespace hm::live::detail {

/// The per-connection limits.
struct ConnectionLimits {
  std::size_t max_request_bytes = 32 * 1024;  ///< request line + headers + any body read, bytes
  double request_deadline_s = 10.0;           ///< the request must have arrived by then, s
  double io_timeout_s = 5.0;                  ///< one wait for the socket to be readable/writable
  std::size_t max_pending = 64;               ///< accepted connections waiting for a worker
};

/// A connection's socket, read within ConnectionLimits (see the file comment).
class GuardedStream : public httplib::Stream {
 public:
  GuardedStream(socket_t sock, const ConnectionLimits& limits);
  bool is_readable() const override;
  bool is_writable() const override;
  ssize_t read(char* ptr, size_t size) override;
  ssize_t write(const char* ptr, size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override;
  void get_local_ip_and_port(std::string& ip, int& port) const override;
  socket_t socket() const override { return sock_; }

 private:
  bool wait(short events, double timeout_s) const;

  socket_t sock_;
  ConnectionLimits limits_;
  std::chrono::steady_clock::time_point deadline_;
  std::size_t read_bytes_ = 0;
};

/// The worker pool: a ThreadPool whose queue holds at most limits.max_pending connections; past
/// that a connection is handled at once on the accepting thread in "shed" mode (503 and close).
class BoundedPool : public httplib::TaskQueue {
 public:
  BoundedPool(std::size_t threads, std::size_t max_pending);
  void enqueue(std::function<void()> fn) override;
  void shutdown() override { pool_.shutdown(); }
  /// True on the thread that handles a shed connection, while it does.
  static bool shedding();

 private:
  httplib::ThreadPool pool_;
  std::atomic<std::size_t> pending_{0};
  std::size_t max_pending_;
};

/// cpp-httplib's Server with every connection handled as the file comment says.
class GuardedServer : public httplib::Server {
 public:
  explicit GuardedServer(const ConnectionLimits& limits) : limits_(limits) {}

 private:
  bool process_and_close_socket(socket_t sock) override;

  ConnectionLimits limits_;
};

}  // namespace hm::live::detail
