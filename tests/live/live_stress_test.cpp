// The live view under many and hostile clients, on loopback addresses only (127.0.0.3, with a
// token, as a laptop would reach a Pi): malformed and oversized requests each get a 4xx or a
// closed connection and never a 2xx, and 50 concurrent clients of every kind (streams read, streams
// never read, pollers with and without the token, slow and oversized requests, connect-and-vanish)
// leave the publishing side's time flat: the control loop's publish calls take no longer than
// without clients, beyond scheduling noise on a shared machine.
#include <gtest/gtest.h>
#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "hm/bridge/live/live_server.hpp"
#include "hm/bridge/live/live_view.hpp"
#include "hm/bridge/mapping/global_map.hpp"
#include "live_test_util.hpp"

namespace {

using hm::live::LiveServer;
using hm::live::LiveServerConfig;
using hm::live::LiveView;
using hm::live::testing::RawSocket;
using Clock = std::chrono::steady_clock;

constexpr const char* kAddr = "127.0.0.3";
const std::string kToken = "stress-token-0123456789";

struct Served {
  LiveView view;
  LiveServer server;
  Served() : server(view, config()) {
    std::string error;
    EXPECT_TRUE(server.start(&error)) << error;
  }
  static LiveServerConfig config() {
    LiveServerConfig cfg;
    cfg.host = kAddr;
    cfg.port = 0;
    cfg.token = kToken;
    return cfg;
  }
  bool healthy() const {
    httplib::Client c(kAddr, server.port());
    c.set_connection_timeout(2, 0);
    c.set_read_timeout(5, 0);
    auto r = c.Get("/api/health", {{"Authorization", "Bearer " + kToken}});
    return r && r->status == 200;
  }
};

/// The first line of the server's answer to raw ("" when it closed without one).
std::string answer_to(int port, const std::string& raw) {
  RawSocket s(port, kAddr);
  if (!s.ok()) return "no connection";
  s.try_send(raw);  // the server may close before taking it all
  const std::string got = s.read_until("\r\n", std::chrono::milliseconds(6000));
  return got.substr(0, got.find("\r\n"));
}

TEST(LiveStress, MalformedAndOversizedRequestsAreRefused) {
  Served s;
  const int port = s.server.port();
  const std::string auth = "Authorization: Bearer " + kToken + "\r\n";
  std::string many_headers;  // 5000 short lines, 50 kB: past the 32 kB a request may take
  for (int i = 0; i < 5000; ++i) many_headers += "X-H" + std::to_string(i) + ": v\r\n";
  struct Case {
    const char* what;
    std::string raw;
  };
  const Case cases[] = {
      {"garbage", "\x16\x03\x01\x02\x00garbage that is not HTTP\r\n\r\n"},
      {"no version", "GET /api/state\r\n\r\n"},
      {"bad version", "GET /api/state HTTP/9.9\r\nHost: x\r\n\r\n"},
      {"URL of 100 kB",
       "GET /api/state?" + std::string(100000, 'a') + " HTTP/1.1\r\nHost: x\r\n\r\n"},
      {"header of 100 kB",
       "GET /api/state HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(100000, 'b') + "\r\n\r\n"},
      {"5000 headers", "GET /api/state HTTP/1.1\r\nHost: x\r\n" + auth + many_headers + "\r\n"},
      {"body of 10 MB announced", "POST /api/state HTTP/1.1\r\nHost: x\r\n" + auth +
                                      "Content-Length: 10000000\r\n\r\n" +
                                      std::string(200000, 'c')},
      {"GET with a body", "GET /api/state HTTP/1.1\r\nHost: x\r\nContent-Length: 5000000\r\n\r\n" +
                              std::string(100000, 'd')},
      {"chunked garbage",
       "POST /api/state HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n"},
      {"negative length", "GET /api/state HTTP/1.1\r\nHost: x\r\nContent-Length: -5\r\n\r\n"},
      {"path traversal", "GET /../../etc/passwd HTTP/1.1\r\nHost: x\r\n" + auth + "\r\n"},
      {"unknown method", "BREW /api/state HTTP/1.1\r\nHost: x\r\n" + auth + "\r\n"},
      {"no token", "GET /api/state HTTP/1.1\r\nHost: x\r\n\r\n"},
      {"token of 100 kB", "GET /api/state HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                              std::string(100000, 't') + "\r\n\r\n"},
  };
  for (const Case& c : cases) {
    const std::string first = answer_to(port, c.raw);
    const bool refused = first.empty() || first.rfind("HTTP/1.1 4", 0) == 0;
    EXPECT_TRUE(refused) << c.what << ": " << first;
  }
  EXPECT_TRUE(s.healthy());
}

TEST(LiveStress, ARequestIsReadWithinItsBudgetAndDeadline) {
  LiveServerConfig cfg = Served::config();
  cfg.request_deadline_s = 1.0;
  LiveView view;
  LiveServer server(view, cfg);
  ASSERT_TRUE(server.start());
  {  // an endless header: the server stops reading after 32 kB and closes
    RawSocket r(server.port(), kAddr);
    r.try_send("GET /api/state HTTP/1.1\r\nHost: x\r\n");
    const std::string lines = [] {
      std::string l;
      for (int i = 0; i < 1000; ++i)
        l += "X-A" + std::to_string(i) + ": " + std::string(60, 'v') + "\r\n";
      return l;
    }();
    std::size_t sent = 0;
    for (int k = 0; k < 400 && r.try_send(lines); ++k) sent += lines.size();
    EXPECT_LT(sent, 4U * 1024 * 1024) << "the server kept reading headers";  // socket buffers only
  }
  {  // a byte every 100 ms: cut off at the deadline
    RawSocket r(server.port(), kAddr);
    const std::string req =
        "GET /api/state HTTP/1.1\r\nHost: x\r\nX-Slow: " + std::string(100, 's');
    const Clock::time_point t0 = Clock::now();
    for (std::size_t k = 0; k < req.size() && r.try_send(req.substr(k, 1)); ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    EXPECT_LT(Clock::now() - t0, std::chrono::milliseconds(2500))
        << "a slow client held its worker past the deadline";
  }
}

TEST(LiveStress, ConnectionsBeyondTheQueueGet503AtOnce) {
  LiveServerConfig cfg = Served::config();
  cfg.max_event_clients = 0;  // 4 workers
  cfg.worker_threads = 1;
  cfg.max_pending_connections = 2;
  cfg.request_deadline_s = 3.0;
  LiveView view;
  LiveServer server(view, cfg);
  ASSERT_TRUE(server.start());
  std::vector<std::unique_ptr<RawSocket>> idle;  // connect, send nothing: 4 workers, then 2 waiting
  for (int i = 0; i < 6; ++i) {
    idle.push_back(std::make_unique<RawSocket>(server.port(), kAddr));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  RawSocket extra(server.port(), kAddr);
  const Clock::time_point t0 = Clock::now();
  const std::string got = extra.read_until("\r\n", std::chrono::milliseconds(2000));
  EXPECT_EQ(got.rfind("HTTP/1.1 503", 0), 0U) << got;
  EXPECT_LT(Clock::now() - t0, std::chrono::milliseconds(1000));
  idle.clear();
}

/// Durations of the control loop's publish calls (as handymap-bridge makes them) over wall_s.
std::vector<double> publish_times_ms(LiveView& view, double wall_s) {
  hm::mapping::GlobalMap map;
  map.ensure_contains({-150, -150}, {149, 149});  // 300 x 300 cells
  nlohmann::ordered_json stats;
  for (int i = 0; i < 90; ++i) stats["field_" + std::to_string(i)] = i * 1.5;  // report-sized
  std::vector<double> ms;
  const Clock::time_point end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                   std::chrono::duration<double>(wall_s));
  for (int i = 0; Clock::now() < end; ++i) {
    for (int k = 0; k < 300; ++k) map.add_logodds({k - 150, (i * 7) % 300 - 150}, (k % 3) - 1.0);
    const Clock::time_point t0 = Clock::now();
    view.publish_map(map);
    view.publish_pose({0.01 * i, 0.0, 0.0});
    view.publish_stats(stats);
    view.publish_sample(0.05 * i, {{"link_errors", 0}});
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // a 50 Hz loop
  }
  return ms;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * double(v.size())))];
}

TEST(LiveStress, FiftyClientsOfEveryKindLeaveThePublisherFlat) {
  Served s;
  const int port = s.server.port();
  const std::vector<double> alone = publish_times_ms(s.view, 2.0);

  std::atomic<bool> stop{false};
  std::atomic<int> ok_answers{0};
  std::atomic<int> refused_answers{0};
  std::atomic<int> max_streams{0};
  const Clock::time_point deadline = Clock::now() + std::chrono::seconds(12);  // hard bound
  const httplib::Headers auth{{"Authorization", "Bearer " + kToken}};
  // 50 clients: 10 stream readers, 10 stream stallers, 10 pollers, 6 token guessers, 3 slowloris,
  // 5 oversized, 6 connect-and-vanish. (Each slow client holds one worker thread, as each stream
  // does: more slowloris clients than free workers would stall the view for the other watchers,
  // never the publisher; see live_server.cpp.)
  const int kinds[] = {10, 10, 10, 6, 3, 5, 6};
  std::vector<int> kind_of;
  for (int k = 0; k < 7; ++k) kind_of.insert(kind_of.end(), static_cast<std::size_t>(kinds[k]), k);
  ASSERT_EQ(kind_of.size(), 50U);
  std::vector<std::thread> clients;
  for (const int kind : kind_of) {
    clients.emplace_back([&, kind] {
      const auto running = [&] { return !stop.load() && Clock::now() < deadline; };
      switch (kind) {
        case 0: {  // a browser: reads its stream (8 get one, the others 503)
          httplib::Client c(kAddr, port);
          c.set_read_timeout(2, 0);
          while (running()) {
            c.Get(("/api/events?token=" + kToken).c_str(),
                  [&](const char*, size_t) { return running(); });
          }
          break;
        }
        case 1: {  // asks for the stream, then never reads
          RawSocket r(port, kAddr);
          r.try_send("GET /api/events?token=" + kToken + " HTTP/1.1\r\nHost: x\r\n\r\n");
          while (running()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
          break;
        }
        case 2: {  // polls the state with the token
          httplib::Client c(kAddr, port);
          c.set_read_timeout(5, 0);
          while (running()) {
            auto r = c.Get("/api/state", auth);
            if (r && r->status == 200) ++ok_answers;
            auto h = c.Get("/api/health", auth);
            if (h && h->status == 200) {
              const int n = nlohmann::json::parse(h->body)["clients"].get<int>();
              int m = max_streams.load();
              while (n > m && !max_streams.compare_exchange_weak(m, n)) {
              }
            }
          }
          break;
        }
        case 3: {  // guesses tokens
          httplib::Client c(kAddr, port);
          c.set_read_timeout(5, 0);
          for (int k = 0; running(); ++k) {
            auto r = c.Get("/api/state", {{"Authorization", "Bearer guess-" + std::to_string(k)}});
            if (r && r->status == 401) ++refused_answers;
          }
          break;
        }
        case 4: {  // slowloris: a header a byte at a time
          RawSocket r(port, kAddr);
          const std::string req =
              "GET /api/state HTTP/1.1\r\nHost: x\r\nX-Slow: " + std::string(4000, 's');
          for (std::size_t k = 0; running() && k < req.size(); ++k) {
            if (!r.try_send(req.substr(k, 1))) break;
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
          }
          break;
        }
        case 5: {  // oversized: headers, URL, body
          while (running()) {
            answer_to(port,
                      "GET /api/state?" + std::string(70000, 'u') + " HTTP/1.1\r\nHost: x\r\n\r\n");
            answer_to(port,
                      "POST /api/state HTTP/1.1\r\nHost: x\r\nContent-Length: 50000000\r\n\r\n" +
                          std::string(300000, 'p'));
            answer_to(port, "GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(70000, 'h') +
                                "\r\n\r\n");
          }
          break;
        }
        default: {  // connect and vanish, or send half a request and vanish
          for (int k = 0; running(); ++k) {
            RawSocket r(port, kAddr);
            if (k % 2 == 1) r.try_send("GET /api/sta");
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
          }
          break;
        }
      }
    });
  }
  const std::vector<double> crowded = publish_times_ms(s.view, 6.0);
  stop = true;
  for (std::thread& t : clients) t.join();

  const double alone_p50 = quantile(alone, 0.5), crowded_p50 = quantile(crowded, 0.5);
  const double alone_p99 = quantile(alone, 0.99), crowded_p99 = quantile(crowded, 0.99);
  const double crowded_max = quantile(crowded, 1.0);
  std::printf(
      "publish time, ms: alone p50 %.3f p99 %.3f (%zu calls); 50 clients p50 %.3f p99 %.3f max "
      "%.3f "
      "(%zu calls); %d state answers, %d guesses refused, at most %d streams\n",
      alone_p50, alone_p99, alone.size(), crowded_p50, crowded_p99, crowded_max, crowded.size(),
      ok_answers.load(), refused_answers.load(), max_streams.load());
  // Flat: the typical call is as fast as alone (the clients share the 2 cores, hence the margin),
  // and no call waited for a client (a socket timeout would show as seconds).
  EXPECT_LT(crowded_p50, 3.0 * alone_p50 + 1.0);
  EXPECT_LT(crowded_max, 250.0);
  EXPECT_GT(crowded.size(), 150U) << "the 50 Hz loop fell behind";
  EXPECT_GT(ok_answers.load(), 0) << "legitimate clients were starved";
  EXPECT_GT(refused_answers.load(), 0);
  EXPECT_LE(max_streams.load(), LiveServerConfig{}.max_event_clients);
  EXPECT_TRUE(s.healthy());
}

}  // namespace
