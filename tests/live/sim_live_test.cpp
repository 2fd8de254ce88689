// handymap-sim's live view and report.html, in-process through run_sim_main(): a busy --http port
// is a runtime error before anything runs, the live view serves the simulated run's map, poses and
// (after the run) the final report, and report.html carries report.json's accuracy figures.
// Compiled only when the suite links hm_sim (tests/live/tests.cmake).
#if __has_include("hm/sim/session.hpp")
#include <gtest/gtest.h>
#include <httplib.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "hm/bridge/live/live_server.hpp"
#include "hm/bridge/live/live_view.hpp"
#include "hm/sim/session.hpp"

namespace {

namespace fs = std::filesystem;
using hm::sim::SimSettings;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

const std::string kSrc = HM_SOURCE_DIR;

/// A fresh empty directory under the system temp folder.
std::string fresh_dir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("hm_sim_live_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// What a run printed to one stream (a temporary file read back after the run).
struct Capture {
  std::FILE* f = std::tmpfile();
  ~Capture() {
    if (f != nullptr) std::fclose(f);
  }
  std::string text() const {
    std::fflush(f);
    std::rewind(f);
    std::string s;
    char buf[4096];
    size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
    return s;
  }
};

SimSettings short_run(const std::string& out, double sim_s) {
  SimSettings s;
  s.world_path = kSrc + "/host_sim/worlds/lab_arena.yaml";
  s.max_sim_s = sim_s;
  s.out_dir = out;
  s.progress_s = 0.0;
  s.print_report = true;
  return s;
}

/// Known (free or occupied) cells in a snapshot's base64 map layer.
size_t known_cells(const std::string& b64) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : c == '/' ? 63 : -1;
  };
  size_t known = 0;
  uint32_t acc = 0;
  int bits = 0;
  for (const char c : b64) {
    const int v = val(c);
    if (v < 0) break;  // '=' padding
    acc = (acc << 6) | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      const uint32_t byte = (acc >> bits) & 0xFFu;
      if ((byte & 3u) == 1u || (byte & 3u) == 2u) ++known;
    }
  }
  return known;
}

TEST(SimLive, BusyPortIsARuntimeErrorBeforeTheRun) {
  hm::live::LiveView other_view;
  hm::live::LiveServerConfig cfg;
  cfg.port = 0;
  hm::live::LiveServer other(other_view, cfg);
  ASSERT_TRUE(other.start());
  const int port = other.port();
  ASSERT_GT(port, 0);
  httplib::Client c("127.0.0.1", port);
  for (int i = 0; i < 100 && !c.Get("/api/health"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));

  const std::string out = fresh_dir("busy");
  SimSettings s = short_run(out, 5.0);
  s.http_port = port;
  Capture o, e;
  const Clock::time_point t0 = Clock::now();
  const int rc = hm::sim::run_sim_main(s, o.f, e.f);
  EXPECT_EQ(rc, hm::sim::kExitRuntime);
  const std::string err = e.text();
  EXPECT_NE(err.find("cannot listen on 127.0.0.1:" + std::to_string(port)), std::string::npos)
      << err;
  EXPECT_NE(err.find("--http " + std::to_string(port)), std::string::npos) << err;
  EXPECT_EQ(o.text().find("live view at"), std::string::npos);
  EXPECT_FALSE(fs::exists(out + "/report.json")) << "the run went ahead";
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 5.0);
  other.stop();
}

TEST(SimLive, HttpWithPtyOrDemoIsAUsageError) {
  Capture o, e;
  SimSettings s;
  s.demo = "square";
  s.http_port = 0;
  EXPECT_EQ(hm::sim::run_sim_main(s, o.f, e.f), hm::sim::kExitUsage);
  EXPECT_NE(e.text().find("--http"), std::string::npos);
  SimSettings p = short_run("", 5.0);
  p.pty = true;
  p.http_port = 0;
  EXPECT_EQ(hm::sim::run_sim_main(p, o.f, e.f), hm::sim::kExitUsage);
  EXPECT_NE(e.text().find("handymap-bridge --http"), std::string::npos);
}

TEST(SimLive, ReportHtmlCarriesTheAccuracyFigures) {
  const std::string out = fresh_dir("report");
  Capture o, e;
  ASSERT_EQ(hm::sim::run_sim_main(short_run(out, 15.0), o.f, e.f), hm::sim::kExitOk) << e.text();
  const json report = json::parse(read_file(out + "/report.json"));
  const std::string html = read_file(out + "/report.html");
  ASSERT_FALSE(html.empty());
  EXPECT_NE(html.find("<h2>Map accuracy</h2>"), std::string::npos);
  for (const char* key :
       {"coverage", "accuracy", "occupied_recall", "occupied_precision", "walls_as_free"}) {
    ASSERT_TRUE(report.contains(key)) << key;
    char cell[96];
    std::snprintf(cell, sizeof cell, "<tr><th>%s</th><td>%.1f %%</td></tr>", key,
                  report[key].get<double>() * 100.0);
    EXPECT_NE(html.find(cell), std::string::npos) << "report.html lacks " << cell;
  }
  EXPECT_GT(report["coverage"].get<double>(), 0.05);  // a real map, not an empty one
  EXPECT_NE(html.find("src=\"data:image/png;base64,"), std::string::npos) << "no map image";
  EXPECT_NE(html.find("true trajectory"), std::string::npos);
  // The summary line lists the outputs and links the page.
  EXPECT_NE(o.text().find("report file://"), std::string::npos) << o.text();
  EXPECT_NE(o.text().find("/report.html"), std::string::npos);
  fs::remove_all(out);
}

TEST(SimLive, ServesTheRunThenTheFinalReportDuringTheLinger) {
  // A free port: bound once by a throwaway server, then handed to the run.
  int port = 0;
  {
    hm::live::LiveView v;
    hm::live::LiveServerConfig cfg;
    cfg.port = 0;
    hm::live::LiveServer probe(v, cfg);
    ASSERT_TRUE(probe.start());
    port = probe.port();
    // Answered once before it stops (cpp-httplib 0.11 loses a stop() that comes before its
    // listening thread runs).
    httplib::Client c("127.0.0.1", port);
    for (int i = 0; i < 100 && !c.Get("/api/health"); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const std::string out = fresh_dir("serve");
  SimSettings s = short_run(out, 20.0);
  s.http_port = port;
  s.http_linger_s = 30.0;
  s.realtime_factor = 20.0;  // about 1 s of wall time: the page can see the robot move
  Capture o, e;
  int rc = -1;
  std::thread run([&] { rc = hm::sim::run_sim_main(s, o.f, e.f); });

  httplib::Client cli("127.0.0.1", port);
  cli.set_connection_timeout(1, 0);
  cli.set_read_timeout(2, 0);
  const Clock::time_point t0 = Clock::now();
  size_t during_known = 0;
  bool saw_truth = false;
  json final_state;
  double pose_first_x = 1e9, pose_first_y = 1e9, moved_m = 0.0;
  while (Clock::now() - t0 < std::chrono::seconds(40)) {
    auto res = cli.Get("/api/state");
    if (res && res->status == 200) {
      const json st = json::parse(res->body);
      if (st["pose"].is_object()) {
        const double x = st["pose"]["x"].get<double>(), y = st["pose"]["y"].get<double>();
        if (pose_first_x > 1e8) {
          pose_first_x = x;
          pose_first_y = y;
        }
        moved_m = std::max(moved_m, std::hypot(x - pose_first_x, y - pose_first_y));
      }
      saw_truth = saw_truth || st["truth"].is_object();
      if (st["stats"].contains("stop_reason")) {  // only the final report has it
        final_state = st;
        break;
      }
      during_known = std::max(during_known, known_cells(st["map"]["cells"].get<std::string>()));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(final_state.is_object()) << "no final report on /api/state within 40 s\n" << e.text();
  EXPECT_GT(during_known, 50u) << "the map gained no known cells while the run was going";
  EXPECT_GT(moved_m, 0.05) << "the robot marker did not move";
  EXPECT_TRUE(saw_truth) << "no true pose in simulation";
  // The final map is the run's map re-rendered with its walls known (BridgeCore::refine_map):
  // cells cleared only through a wall not yet mapped drop back to unknown, so it may know a few
  // per cent fewer cells than the last live frame, never a stale or empty map.
  EXPECT_GE(double(known_cells(final_state["map"]["cells"].get<std::string>())),
            0.9 * double(during_known));
  EXPECT_GT(final_state["traj"].size(), 2u);
  EXPECT_GT(final_state["truth_traj"].size(), 2u);

  // Still lingering: the server answers until the stop request, which ends the linger at once.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  auto health = cli.Get("/api/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  const Clock::time_point stop_at = Clock::now();
  hm::sim::request_stop();
  run.join();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - stop_at).count(), 3.0);
  EXPECT_EQ(rc, hm::sim::kExitOk) << e.text();
  EXPECT_NE(
      o.text().find("handymap-sim: live view at http://127.0.0.1:" + std::to_string(port) + "/"),
      std::string::npos);
  const json report = json::parse(read_file(out + "/report.json"));
  EXPECT_DOUBLE_EQ(final_state["stats"]["coverage"].get<double>(),
                   report["coverage"].get<double>());
  // the time series ran on simulated time, its last point is the report's
  ASSERT_GT(final_state["series"].size(), 3u);
  const json& last = final_state["series"].back();
  EXPECT_DOUBLE_EQ(last["coverage"].get<double>(), report["coverage"].get<double>());
  EXPECT_NEAR(last["t"].get<double>(), report["sim_time_s"].get<double>(), 1e-3);
  EXPECT_DOUBLE_EQ(last["pose_error_m"].get<double>(), report["estimate_error_m"].get<double>());
  EXPECT_FALSE(cli.Get("/api/health")) << "the server outlived the run";
  fs::remove_all(out);
}

}  // namespace
#endif
