// LiveServer over real loopback sockets: the page and its assets, the error contract (404 / 405 /
// 400 / 503, garbage on the wire), the snapshot endpoint, the event stream (snapshot first, then
// deltas), and the promise that a slow or vanished client costs the producer nothing.
#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "hm/bridge/live/live_server.hpp"
#include "hm/bridge/live/live_view.hpp"
#include "hm/bridge/mapping/global_map.hpp"
#include "live_test_util.hpp"

namespace {

using hm::live::LiveServer;
using hm::live::LiveServerConfig;
using hm::live::LiveView;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
using hm::live::testing::RawSocket;

struct Fixture {
  LiveView view;
  LiveServer server;
  explicit Fixture(LiveServerConfig cfg = {}) : server(view, with_any_port(cfg)) {
    std::string error;
    EXPECT_TRUE(server.start(&error)) << error;
  }
  static LiveServerConfig with_any_port(LiveServerConfig cfg) {
    cfg.port = 0;
    return cfg;
  }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", server.port());
    c.set_read_timeout(5, 0);
    return c;
  }
  int clients() const {
    auto r = client().Get("/api/health");
    return r && r->status == 200 ? json::parse(r->body)["clients"].get<int>() : -1;
  }
};

TEST(LiveServer, ServesThePageAndItsAssets) {
  Fixture f;
  ASSERT_GT(f.server.port(), 0);
  EXPECT_EQ(f.server.url(), "http://127.0.0.1:" + std::to_string(f.server.port()) + "/");
  auto c = f.client();
  struct Case {
    const char* path;
    const char* type;
    const char* needle;
  };
  for (const Case& k :
       {Case{"/", "text/html", "HandyMap live view"}, Case{"/index.html", "text/html", "<canvas"},
        Case{"/app.js", "text/javascript", "EventSource"},
        Case{"/panels.js", "text/javascript", "hmPanels"},
        Case{"/style.css", "text/css", "#map"}}) {
    auto r = c.Get(k.path);
    ASSERT_TRUE(r) << k.path;
    EXPECT_EQ(r->status, 200) << k.path;
    EXPECT_EQ(r->get_header_value("Content-Type").rfind(k.type, 0), 0U) << k.path;
    EXPECT_NE(r->body.find(k.needle), std::string::npos) << k.path;
  }
  // the embedded copy is the committed file
  std::string type;
  const std::string* js = hm::live::embedded_asset("app.js", &type);
  ASSERT_NE(js, nullptr);
  EXPECT_EQ(c.Get("/app.js")->body, *js);
  EXPECT_EQ(hm::live::embedded_asset("secret.txt", nullptr), nullptr);
}

TEST(LiveServer, BadRequestsGet4xxAndTheServerSurvives) {
  Fixture f;
  auto c = f.client();
  auto r = c.Get("/no/such/thing");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 404);
  EXPECT_EQ(json::parse(r->body)["status"], 404);
  EXPECT_EQ(c.Get("/../etc/passwd")->status, 404);
  r = c.Post("/api/state", "x", "text/plain");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 405);
  EXPECT_EQ(r->get_header_value("Allow"), "GET, HEAD");
  EXPECT_EQ(c.Delete("/")->status, 405);
  EXPECT_EQ(c.Put("/api/events", "", "text/plain")->status, 405);
  EXPECT_EQ(c.Post("/nowhere", "", "text/plain")->status, 404);
  EXPECT_EQ(c.Get("/api/state?since=abc")->status, 400);
  EXPECT_EQ(c.Get("/api/events?x=1")->status, 400);
  {
    RawSocket s(f.server.port());
    ASSERT_TRUE(s.ok());
    s.send_text("THIS IS NOT HTTP\r\n\r\n");
    const std::string reply = s.read_until("\r\n", std::chrono::milliseconds(3000));
    EXPECT_EQ(reply.rfind("HTTP/1.1 400", 0), 0U) << reply;
  }
  {
    RawSocket s(f.server.port());
    ASSERT_TRUE(s.ok());
    s.send_text("POST /api/state HTTP/1.1\r\nHost: x\r\nContent-Length: 999999999\r\n\r\n");
    const std::string reply = s.read_until("\r\n", std::chrono::milliseconds(3000));
    EXPECT_EQ(reply.rfind("HTTP/1.1 4", 0), 0U) << reply;
  }
  { RawSocket s(f.server.port()); }  // connects and vanishes
  r = c.Get("/api/health");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

TEST(LiveServer, StateEndpointReturnsTheSnapshot) {
  Fixture f;
  hm::mapping::GlobalMap map;
  map.add_logodds({3, 4}, 3.0);
  f.view.publish_map(map);
  f.view.publish_pose({0.25, 0.5, 1.0});
  f.view.tick();
  auto r = f.client().Get("/api/state");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
  const json s = json::parse(r->body);
  EXPECT_EQ(s["type"], "snapshot");
  EXPECT_GE(s["seq"].get<uint64_t>(), 1U);
  EXPECT_EQ(s["pose"]["x"], 0.25);
  EXPECT_EQ(s["map"]["w"].get<int>() * s["map"]["h"].get<int>(), map.width() * map.height());
}

TEST(LiveServer, EventStreamSendsSnapshotThenDeltas) {
  Fixture f;
  std::atomic<bool> stop{false};
  std::thread producer([&] {
    double x = 0.0;
    while (!stop) {
      f.view.publish_pose({x, 0.0, 0.0});
      x += 0.1;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  std::string stream;
  auto c = f.client();
  auto r = c.Get("/api/events", [&](const char* data, size_t n) {
    stream.append(data, n);
    return stream.find("\"type\":\"delta\"") == std::string::npos;  // stop after the first delta
  });
  stop = true;
  producer.join();
  const size_t snap = stream.find("data: {\"type\":\"snapshot\"");
  const size_t delta = stream.find("data: {\"type\":\"delta\"");
  EXPECT_EQ(snap, 0U) << stream.substr(0, 200);
  ASSERT_NE(delta, std::string::npos);
  EXPECT_LT(snap, delta);
  // the server notices the closed stream and releases its slot
  const auto end = Clock::now() + std::chrono::seconds(4);
  while (f.clients() != 0 && Clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(f.clients(), 0);
}

TEST(LiveServer, TooManyStreamsGet503) {
  LiveServerConfig cfg;
  cfg.max_event_clients = 1;
  Fixture f(cfg);
  RawSocket s(f.server.port());
  ASSERT_TRUE(s.ok());
  s.send_text("GET /api/events HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_NE(s.read_until("snapshot", std::chrono::milliseconds(3000)).find("text/event-stream"),
            std::string::npos);
  auto r = f.client().Get("/api/events");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503);
  s.close();  // vanishes without a word: the keepalive write fails and frees the slot
  const auto end = Clock::now() + std::chrono::seconds(5);
  while (f.clients() != 0 && Clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(f.clients(), 0);
}

TEST(LiveServer, ASlowClientDoesNotSlowTheProducer) {
  Fixture f;
  RawSocket stalled(f.server.port());  // asks for the stream, then never reads
  ASSERT_TRUE(stalled.ok());
  stalled.send_text("GET /api/events HTTP/1.1\r\nHost: x\r\n\r\n");
  hm::mapping::GlobalMap map;
  map.ensure_contains({-200, -200}, {199, 199});  // 400 x 400 cells: ~210 kB per snapshot
  double worst_s = 0.0;
  for (int i = 0; i < 60; ++i) {
    for (int k = 0; k < 400; ++k) map.add_logodds({k - 200, i * 3 - 90}, (k % 3) - 1.0);
    const auto t0 = Clock::now();
    f.view.publish_map(map);
    f.view.publish_pose({0.01 * i, 0.0, 0.0});
    worst_s = std::max(worst_s, std::chrono::duration<double>(Clock::now() - t0).count());
    f.view.tick();  // as the server's tick thread does, but many times faster
  }
  EXPECT_LT(worst_s, 0.25);  // a copy of 160k cells; never a wait for the stalled socket
  const auto t0 = Clock::now();
  auto r = f.client().Get("/api/health");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(2));
}

TEST(LiveServer, BusyPortIsReportedAndStopIsPrompt) {
  Fixture f;
  LiveView other;
  LiveServerConfig cfg;
  cfg.port = f.server.port();
  LiveServer second(other, cfg);
  std::string error;
  EXPECT_FALSE(second.start(&error));
  EXPECT_EQ(error,
            "cannot listen on 127.0.0.1:" + std::to_string(cfg.port) + ": address already in use");
  EXPECT_EQ(second.port(), 0);

  RawSocket s(f.server.port());  // an open stream must not hold stop() up
  s.send_text("GET /api/events HTTP/1.1\r\nHost: x\r\n\r\n");
  s.read_until("snapshot", std::chrono::milliseconds(3000));
  const auto t0 = Clock::now();
  f.server.stop();
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(4));
  f.server.stop();  // idempotent
}

}  // namespace
