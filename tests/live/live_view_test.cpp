// LiveView: a client that applies the snapshot and then every delta must end up with exactly the
// map the producer holds (checked cell by cell against GlobalMap's own accessors), sequence numbers
// run without gaps, slow subscribers are switched to a snapshot instead of growing a queue, and the
// producer-side rate limiter and trajectory thinning behave as documented.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "hm/bridge/live/live_view.hpp"
#include "hm/bridge/mapping/global_map.hpp"

namespace {

using hm::live::LiveView;
using hm::live::LiveViewConfig;
using hm::mapping::Cell;
using hm::mapping::GlobalMap;
using nlohmann::json;

/// Independent base64 decoder (table built from the RFC 4648 alphabet).
std::vector<uint8_t> b64_decode(const std::string& s) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<uint8_t> out;
  uint32_t acc = 0;
  int bits = 0;
  for (const char c : s) {
    if (c == '=') break;
    const size_t v = alphabet.find(c);
    EXPECT_NE(v, std::string::npos);
    acc = acc << 6 | uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(uint8_t(acc >> bits));
    }
  }
  return out;
}

/// What a browser holds: global cell -> byte (class | code << 2), plus the sequence number.
struct Client {
  std::map<std::pair<int32_t, int32_t>, uint8_t> cells;
  uint64_t seq = 0;
  int snapshots = 0;
  int deltas = 0;
  int gaps = 0;
  size_t traj = 0;

  void apply(const std::string& text) {
    const json m = json::parse(text);
    if (m["type"] == "snapshot") {
      ++snapshots;
      cells.clear();
      const json& mp = m["map"];
      const std::vector<uint8_t> bytes = b64_decode(mp["cells"].get<std::string>());
      const int32_t w = mp["w"], h = mp["h"], ox = mp["ox"], oy = mp["oy"];
      EXPECT_EQ(bytes.size(), size_t(w) * size_t(h));
      for (int32_t y = 0; y < h; ++y) {
        for (int32_t x = 0; x < w; ++x) {
          const uint8_t v = bytes[size_t(y) * size_t(w) + size_t(x)];
          if (v != 0) cells[{ox + x, oy + y}] = v;
        }
      }
      seq = m["seq"];
      traj = m["traj"].size();
      return;
    }
    ASSERT_EQ(m["type"], "delta");
    if (m["seq"].get<uint64_t>() != seq + 1) {
      ++gaps;
    }
    ++deltas;
    seq = m["seq"];
    if (m.contains("cells")) {
      const json& c = m["cells"];
      ASSERT_EQ(c.size() % 3, 0U);
      for (size_t i = 0; i < c.size(); i += 3) {
        cells[{c[i].get<int32_t>(), c[i + 1].get<int32_t>()}] = c[i + 2].get<uint8_t>();
      }
    }
    if (m.contains("traj_add")) traj += m["traj_add"].size();
  }

  /// Drains everything queued for sub.
  void drain(hm::live::Subscription& sub) {
    while (auto msg = sub.next(std::chrono::milliseconds(0))) apply(*msg);
  }
};

/// Expected byte of cell c from the map's public accessors.
uint8_t expected(const GlobalMap& map, Cell c) {
  return uint8_t(uint8_t(map.cell_class(c)) | map.count_code(c) << 2);
}

void expect_same(const GlobalMap& map, const Client& cl) {
  size_t mismatches = 0;
  for (int32_t y = map.origin_y(); y < map.origin_y() + map.height(); ++y) {
    for (int32_t x = map.origin_x(); x < map.origin_x() + map.width(); ++x) {
      const auto it = cl.cells.find({x, y});
      const uint8_t got = it == cl.cells.end() ? 0 : it->second;
      mismatches += got != expected(map, {x, y}) ? 1U : 0U;
    }
  }
  EXPECT_EQ(mismatches, 0U);
}

/// Random edits to both layers inside [-span, span)^2 cells.
void scribble(GlobalMap& map, std::mt19937& rng, int n, int32_t span) {
  std::uniform_int_distribution<int32_t> coord(-span, span - 1);
  std::uniform_int_distribution<int> code(0, 15);
  std::uniform_real_distribution<double> lo(-1.5, 1.5);
  for (int i = 0; i < n; ++i) {
    const Cell c{coord(rng), coord(rng)};
    if (i % 2 == 0) {
      map.add_logodds(c, lo(rng));
    } else {
      map.set_count_code(c, uint8_t(code(rng)));
    }
  }
}

TEST(LiveView, Base64MatchesRfc4648Vectors) {
  const std::pair<const char*, const char*> cases[] = {{"", ""},
                                                       {"f", "Zg=="},
                                                       {"fo", "Zm8="},
                                                       {"foo", "Zm9v"},
                                                       {"foob", "Zm9vYg=="},
                                                       {"fooba", "Zm9vYmE="},
                                                       {"foobar", "Zm9vYmFy"}};
  for (const auto& c : cases) {
    const std::string in(c.first);
    EXPECT_EQ(hm::live::base64_encode(reinterpret_cast<const uint8_t*>(in.data()), in.size()),
              c.second);
  }
  const uint8_t all[3] = {0xff, 0xef, 0x00};
  EXPECT_EQ(hm::live::base64_encode(all, 3), "/+8A");
}

TEST(LiveView, SnapshotPlusDeltasReproduceTheMapWhileItGrows) {
  GlobalMap map;
  LiveView view;
  std::mt19937 rng(7);
  Client early;  // subscribed before anything was published
  auto sub = view.subscribe();
  early.drain(*sub);  // the (empty) first snapshot
  for (int round = 0; round < 30; ++round) {
    // grows from a 64-cell chunk to several chunks in every direction
    scribble(map, rng, 200, 20 + round * 6);
    view.publish_map(map);
    view.publish_pose({0.01 * round, 0.0, 0.0});
    EXPECT_TRUE(view.tick());
    early.drain(*sub);
    if (round == 12) {
      Client late;  // a page opened mid-run
      auto late_sub = view.subscribe();
      late.drain(*late_sub);
      EXPECT_EQ(late.snapshots, 1);
      EXPECT_EQ(late.seq, view.seq());
      expect_same(map, late);
    }
  }
  EXPECT_EQ(early.snapshots, 1);
  EXPECT_EQ(early.deltas, 30);
  EXPECT_EQ(early.gaps, 0);
  EXPECT_EQ(early.seq, 30U);
  EXPECT_EQ(view.seq(), 30U);
  expect_same(map, early);
  // the snapshot endpoint agrees too
  Client fresh;
  fresh.apply(view.snapshot_json());
  expect_same(map, fresh);
  EXPECT_EQ(fresh.traj, early.traj);
}

TEST(LiveView, KnownAndCountedCellsAreCounted) {
  GlobalMap map;
  map.add_logodds({1, 1}, 3.0);   // occupied
  map.add_logodds({2, 1}, -3.0);  // free
  map.add_logodds({3, 1}, 0.1);   // touched but unknown
  map.set_count_code({5, 5}, 4);
  map.set_count_code({1, 1}, 2);
  LiveView view;
  view.publish_map(map);
  view.tick();
  EXPECT_EQ(view.known_cells(), 2U);
  EXPECT_EQ(view.counted_cells(), 2U);
}

TEST(LiveView, NothingPublishedMeansNoDelta) {
  LiveView view;
  EXPECT_FALSE(view.tick());
  GlobalMap map;
  map.add_logodds({0, 0}, 3.0);
  view.publish_map(map);
  EXPECT_TRUE(view.tick());
  view.publish_map(map);  // same content again: no cell changed, no geometry change
  EXPECT_FALSE(view.tick());
  EXPECT_EQ(view.seq(), 1U);
}

TEST(LiveView, SlowSubscriberIsResetToASnapshotNotAnEndlessQueue) {
  LiveViewConfig cfg;
  cfg.client_queue_events = 4;
  LiveView view(cfg);
  auto slow = view.subscribe();
  auto fast = view.subscribe();
  Client fast_client;
  fast_client.drain(*fast);
  ASSERT_TRUE(slow->next(std::chrono::milliseconds(0)).has_value());  // its first snapshot
  GlobalMap map;
  for (int i = 0; i < 20; ++i) {
    map.add_logodds({i, 0}, 3.0);
    view.publish_map(map);
    view.tick();
    fast_client.drain(*fast);
  }
  EXPECT_EQ(fast_client.gaps, 0);
  EXPECT_EQ(fast_client.deltas, 20);
  EXPECT_GE(slow->resyncs(), 1U);
  Client slow_client;
  slow_client.drain(*slow);
  EXPECT_EQ(slow_client.snapshots, 1);  // one snapshot ...
  EXPECT_EQ(slow_client.seq, 20U);      // ... holding everything
  EXPECT_LE(slow_client.deltas, int(cfg.client_queue_events));
  EXPECT_EQ(slow_client.gaps, 0);
  expect_same(map, slow_client);
}

TEST(LiveView, HugeChangeBecomesASnapshot) {
  LiveViewConfig cfg;
  cfg.max_delta_cells = 10;
  LiveView view(cfg);
  auto sub = view.subscribe();
  Client cl;
  cl.drain(*sub);
  GlobalMap map;
  for (int i = 0; i < 50; ++i) map.add_logodds({i, i}, 3.0);
  view.publish_map(map);
  view.tick();
  cl.drain(*sub);
  EXPECT_EQ(cl.snapshots, 2);
  EXPECT_EQ(cl.deltas, 0);
  expect_same(map, cl);
}

TEST(LiveView, TrajectoryKeepsOnlyPointsThatMoved) {
  LiveViewConfig cfg;
  cfg.trajectory_min_step_m = 0.05;
  cfg.max_trajectory_points = 5;
  LiveView view(cfg);
  for (int i = 0; i < 100; ++i) {
    const hm::mapping::Pose2 p{0.001 * i, 0.0, 0.0};  // 1 mm steps: a point every 50 mm
    view.publish_pose(p, &p);
  }
  view.tick();
  const json s = json::parse(view.snapshot_json());
  ASSERT_EQ(s["traj"].size(), 2U);  // x = 0 and x = 0.05
  EXPECT_NEAR(s["traj"][1][0].get<double>(), 0.05, 1e-9);
  EXPECT_EQ(s["truth_traj"].size(), 2U);
  EXPECT_NEAR(s["pose"]["x"].get<double>(), 0.099, 1e-9);
  for (int i = 0; i < 100; ++i) {
    const hm::mapping::Pose2 p{1.0 + 0.1 * i, 0.0, 0.0};
    view.publish_pose(p);
  }
  view.tick();
  EXPECT_EQ(json::parse(view.snapshot_json())["traj"].size(), 5U);  // capped
}

TEST(LiveView, FrontiersPathAndStatsAreReplaced) {
  LiveView view;
  hm::mapping::Frontier f;
  f.cells = {{1, 2}, {2, 2}};
  f.centroid_x_cells = 1.5;
  f.centroid_y_cells = 2.0;
  view.publish_frontiers({f});
  view.publish_path({{0.5, 0.25}, {1.0, 1.0}});
  view.publish_stats({{"frames_ok", 12}, {"link", {{"rtt_s", 0.01}}}});
  view.tick();
  const json s = json::parse(view.snapshot_json());
  EXPECT_EQ(s["frontiers"]["cells"], json::array({1, 2, 2, 2}));
  EXPECT_EQ(s["frontiers"]["centroids"], json::array({1.5, 2.0, 2.0}));
  EXPECT_EQ(s["path"], json::parse("[[0.5,0.25],[1.0,1.0]]"));
  EXPECT_EQ(s["stats"]["frames_ok"], 12);
  view.publish_path({});
  view.tick();
  EXPECT_TRUE(json::parse(view.snapshot_json())["path"].empty());
}

TEST(LiveView, TimeSeriesIsBoundedAndTheDeltasRebuildIt) {
  LiveViewConfig cfg;
  cfg.max_series_points = 16;
  cfg.series_min_step_s = 1.0;
  LiveView view(cfg);
  GlobalMap map;
  map.add_logodds({0, 0}, 3.0);
  view.publish_map(map);
  view.tick();
  auto sub = view.subscribe();
  std::vector<json> client = json::parse(*sub->next(std::chrono::milliseconds(0)))["series"];
  EXPECT_TRUE(client.empty());
  size_t replaced = 0;
  for (int i = 0; i <= 400; ++i) {  // 100 s at 4 samples per second
    const double t_s = 0.25 * i;
    view.publish_sample(t_s, {{"coverage", t_s / 100.0}, {"link_errors", i / 40}});
    ASSERT_TRUE(view.tick());
    const json d = json::parse(*sub->next(std::chrono::milliseconds(0)));
    ASSERT_TRUE(d.contains("series_tail"));
    const size_t from = d["series_tail"]["from"];
    ASSERT_LE(from, client.size());
    replaced += from < client.size() ? 1U : 0U;
    client.resize(from);
    for (const json& p : d["series_tail"]["points"]) client.push_back(p);
    ASSERT_LE(client.size(), cfg.max_series_points);
  }
  EXPECT_GT(replaced, 300U);  // most samples only move the last point
  const json snap = json::parse(view.snapshot_json());
  EXPECT_EQ(json(client), snap["series"]);
  ASSERT_GE(client.size(), 8U);
  EXPECT_EQ(client.front()["t"], 0.0);
  EXPECT_EQ(client.back()["t"], 100.0);  // the last point follows the latest sample
  EXPECT_EQ(client.back()["coverage"], 1.0);
  EXPECT_EQ(client.back()["link_errors"], 10);
  EXPECT_EQ(client.back()["known_cells"], 1);
  for (size_t i = 1; i < client.size(); ++i)
    EXPECT_GT(client[i]["t"].get<double>(), client[i - 1]["t"].get<double>());
  // another clock (an earlier time) starts the series over
  view.publish_sample(3.0, json::object());
  view.tick();
  EXPECT_EQ(json::parse(view.snapshot_json())["series"].size(), 1U);
}

TEST(LiveView, PublishDueLimitsTheRate) {
  LiveViewConfig cfg;
  cfg.publish_rate_hz = 20.0;
  LiveView view(cfg);
  EXPECT_TRUE(view.publish_due());
  EXPECT_FALSE(view.publish_due());
  int hits = 1;
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(300);
  while (std::chrono::steady_clock::now() < end) {
    hits += view.publish_due() ? 1 : 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_GE(hits, 3);  // 300 ms at 20 Hz: about 7
  EXPECT_LE(hits, 8);
}

TEST(LiveView, ShutdownWakesWaitingSubscribers) {
  LiveView view;
  auto sub = view.subscribe();
  ASSERT_TRUE(sub->next(std::chrono::milliseconds(0)).has_value());
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    view.shutdown();
  });
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(sub->next(std::chrono::milliseconds(5000)).has_value());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(2000));
  EXPECT_TRUE(sub->closed());
  t.join();
}

TEST(LiveView, DroppedSubscribersAreForgotten) {
  LiveView view;
  {
    auto a = view.subscribe();
    auto b = view.subscribe();
    EXPECT_EQ(view.subscriber_count(), 2U);
  }
  EXPECT_EQ(view.subscriber_count(), 0U);
  view.publish_pose({1.0, 2.0, 0.5});
  EXPECT_TRUE(view.tick());
}

}  // namespace
