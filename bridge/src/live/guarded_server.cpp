#include "guarded_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string>

namespace hm::live::detail {
namespace {

thread_local bool t_shedding = false;

using Clock = std::chrono::steady_clock;

/// "ip", port of a socket address.
void address_of(const sockaddr_storage& a, std::string& ip, int& port) {
  char buf[INET6_ADDRSTRLEN] = {};
  if (a.ss_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(&a);
    ::inet_ntop(AF_INET, &v4->sin_addr, buf, sizeof buf);
    port = ntohs(v4->sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&a);
    ::inet_ntop(AF_INET6, &v6->sin6_addr, buf, sizeof buf);
    port = ntohs(v6->sin6_port);
  }
  ip = buf;
}

}  // namespace

GuardedStream::GuardedStream(socket_t sock, const ConnectionLimits& limits)
    : sock_(sock),
      limits_(limits),
      deadline_(Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(limits.request_deadline_s))) {}

bool GuardedStream::wait(short events, double timeout_s) const {
  pollfd p{sock_, events, 0};
  const int ms = static_cast<int>(std::max(0.0, timeout_s) * 1000.0);
  for (;;) {
    const int n = ::poll(&p, 1, ms);
    if (n < 0 && errno == EINTR) continue;
    return n > 0 && (p.revents & (events | POLLHUP | POLLERR)) != 0 && (p.revents & POLLNVAL) == 0;
  }
}

bool GuardedStream::is_readable() const {
  const double left_s = std::chrono::duration<double>(deadline_ - Clock::now()).count();
  return left_s > 0.0 && wait(POLLIN, std::min(left_s, limits_.io_timeout_s));
}

bool GuardedStream::is_writable() const {
  if (!wait(POLLOUT, limits_.io_timeout_s)) return false;
  char c = 0;  // alive: no hang-up and no end of stream waiting
  const ssize_t n = ::recv(sock_, &c, 1, MSG_PEEK | MSG_DONTWAIT);
  return n != 0 && !(n < 0 && errno != EAGAIN && errno != EWOULDBLOCK);
}

ssize_t GuardedStream::read(char* ptr, size_t size) {
  if (read_bytes_ >= limits_.max_request_bytes || !is_readable()) return -1;
  const size_t n = std::min(size, limits_.max_request_bytes - read_bytes_);
  for (;;) {
    const ssize_t got = ::recv(sock_, ptr, n, 0);
    if (got < 0 && errno == EINTR) continue;
    if (got > 0) read_bytes_ += static_cast<size_t>(got);
    return got;
  }
}

ssize_t GuardedStream::write(const char* ptr, size_t size) {
  size_t done = 0;
  while (done < size) {
    if (!wait(POLLOUT, limits_.io_timeout_s)) return -1;
    const ssize_t n = ::send(sock_, ptr + done, size - done, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) continue;
      return -1;
    }
    done += static_cast<size_t>(n);
  }
  return static_cast<ssize_t>(size);
}

void GuardedStream::get_remote_ip_and_port(std::string& ip, int& port) const {
  sockaddr_storage a{};
  socklen_t len = sizeof a;
  if (::getpeername(sock_, reinterpret_cast<sockaddr*>(&a), &len) == 0) address_of(a, ip, port);
}

void GuardedStream::get_local_ip_and_port(std::string& ip, int& port) const {
  sockaddr_storage a{};
  socklen_t len = sizeof a;
  if (::getsockname(sock_, reinterpret_cast<sockaddr*>(&a), &len) == 0) address_of(a, ip, port);
}

BoundedPool::BoundedPool(std::size_t threads, std::size_t max_pending)
    : pool_(threads), max_pending_(max_pending) {}

void BoundedPool::enqueue(std::function<void()> fn) {
  if (pending_.load() >= max_pending_) {
    t_shedding = true;  // answered on this (the accepting) thread without reading: microseconds
    fn();
    t_shedding = false;
    return;
  }
  ++pending_;
  pool_.enqueue([this, job = std::move(fn)] {
    --pending_;
    job();
  });
}

bool BoundedPool::shedding() {
  return t_shedding;
}

bool GuardedServer::process_and_close_socket(socket_t sock) {
  bool ok = false;
  if (BoundedPool::shedding()) {
    static const std::string kBody =
        "{\"error\":\"too many connections waiting\",\"status\":503}\n";
    static const std::string kBusy =
        "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\n"
        "Content-Length: " +
        std::to_string(kBody.size()) + "\r\nConnection: close\r\n\r\n" + kBody;
    ::send(sock, kBusy.data(), kBusy.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  } else {
    GuardedStream strm(sock, limits_);
    bool closed = false;
    ok = process_request(strm, true, closed, nullptr);
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return ok;
}

}  // namespace hm::live::detail

// Rationale
// - One request per connection: a kept-alive connection would hold its worker between requests,
//   and the page makes one request and one event stream, so keep-alive buys nothing here.
// - The read budget counts every byte read from the connection, so a request that announces a
//   large body cannot make the server read it; cpp-httplib's own checks (URI length, the 64 KB
//   payload limit, 405 before any body is read) answer first in the ordinary cases.
