#include "board_check_cli.hpp"

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <vector>

#include "hm/bridge/check/board_check.hpp"
#include "hm/bridge/link/transport.hpp"

namespace {

volatile std::sig_atomic_t g_check_signal = 0;

void on_check_signal(int sig) {
  g_check_signal = sig;
}

double now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

void log_line(const std::string& s) {
  std::fprintf(stderr, "handymap-bridge: %s\n", s.c_str());
}

}  // namespace

int run_board_check(const std::string& port, int baud, double timeout_s) {
  hm::link::ReconnectingSerial serial(port, baud);
  if (serial.open() != hm::Status::Ok) {
    log_line(serial.last_error());
    return 3;
  }
  std::signal(SIGINT, on_check_signal);
  std::signal(SIGTERM, on_check_signal);
  hm::check::CheckConfig cfg;
  cfg.test_timeout_s = timeout_s;
  hm::check::CheckSession check(cfg, log_line);
  log_line("check: port " + port + " open at " + std::to_string(baud) +
           " 8N1; waiting for the board's Hello");
  std::vector<uint8_t> tx, rx(4096);
  while (check.status() == hm::check::CheckStatus::Running) {
    if (g_check_signal != 0) {
      log_line("check interrupted");
      return 128 + g_check_signal;
    }
    const double t = now_s();
    if (serial.service(t)) check.on_transport_reopened(t);
    size_t got = 0;
    serial.read(rx.data(), rx.size(), &got);
    if (got > 0) check.on_bytes(rx.data(), got, t);
    check.poll(t, tx);
    if (!tx.empty()) {
      size_t sent = 0;
      serial.write(tx.data(), tx.size(), &sent);
      tx.erase(tx.begin(), tx.begin() + static_cast<std::ptrdiff_t>(sent));
    }
    if (got == 0) ::usleep(2000);
  }
  if (check.status() != hm::check::CheckStatus::Done) {
    std::printf("check: FAIL: %s\n", check.failure().c_str());
    return 8;
  }
  const hm::proto::Hello& h = check.hello();
  std::printf("board check: '%.*s' (%d sonar%s)\n", static_cast<int>(sizeof(h.board_name)),
              h.board_name, h.sonar_count, h.sonar_count == 1 ? "" : "s");
  std::fputs(hm::check::format_check_table(check.items()).c_str(), stdout);
  for (const hm::check::CheckItem& it : check.items()) {
    if (it.verdict == hm::check::Verdict::Fail) return 7;
  }
  return 0;
}
