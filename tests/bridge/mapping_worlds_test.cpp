// End to end on the shared worlds (skipped when ../shared is absent): both explorers drive an
// idealised robot (teleported from waypoint to waypoint, ray-cast sonar ring) through the
// GlobalMap, then the map is scored against the world with score_map. Prints one line per run.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hm/bridge/mapping/accuracy.hpp"
#include "hm/bridge/mapping/explorer.hpp"
#include "hm/bridge/mapping/export.hpp"

namespace hm::mapping {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct World {
  TruthGrid truth;
  Point2 start;
  bool occupied(double x, double y) const {
    const int32_t i = int32_t(std::floor((x - truth.origin_x_m) / truth.resolution_m));
    const int32_t j = int32_t(std::floor((y - truth.origin_y_m) / truth.resolution_m));
    if (i < 0 || j < 0 || i >= truth.width || j >= truth.height) {
      return true;
    }
    return truth.cells[size_t(j * truth.width + i)] != uint8_t(CellClass::Free);
  }
};

// Minimal map_server reader for the shared worlds (binary PGM, trinary rule, start key).
bool load_world(const std::string& yaml_path, World& w) {
  std::ifstream y(yaml_path);
  if (!y) {
    return false;
  }
  std::string line;
  std::string image;
  double occ = 0.65;
  double fre = 0.196;
  int negate = 0;
  while (std::getline(y, line)) {
    std::istringstream s(line);
    std::string key;
    s >> key;
    char c = 0;
    if (key == "image:") {
      s >> image;
    } else if (key == "resolution:") {
      s >> w.truth.resolution_m;
    } else if (key == "origin:") {
      s >> c >> w.truth.origin_x_m >> c >> w.truth.origin_y_m;
    } else if (key == "negate:") {
      s >> negate;
    } else if (key == "occupied_thresh:") {
      s >> occ;
    } else if (key == "free_thresh:") {
      s >> fre;
    } else if (key == "start:") {
      s >> c >> w.start.x_m >> c >> w.start.y_m;
    }
  }
  const std::string dir = yaml_path.substr(0, yaml_path.find_last_of('/') + 1);
  std::ifstream p(dir + image, std::ios::binary);
  std::string magic;
  int maxval = 0;
  p >> magic >> w.truth.width >> w.truth.height >> maxval;
  p.get();
  if (magic != "P5" || maxval != 255) {
    return false;
  }
  std::vector<uint8_t> px(size_t(w.truth.width * w.truth.height));
  p.read(reinterpret_cast<char*>(px.data()), std::streamsize(px.size()));
  w.truth.cells.resize(px.size());
  for (int32_t row = 0; row < w.truth.height; ++row) {
    for (int32_t x = 0; x < w.truth.width; ++x) {
      const double v = negate != 0 ? 255.0 - px[size_t(row * w.truth.width + x)]
                                   : px[size_t(row * w.truth.width + x)];
      const double prob = (255.0 - v) / 255.0;
      const CellClass k =
          prob > occ ? CellClass::Occupied : (prob < fre ? CellClass::Free : CellClass::Unknown);
      w.truth.cells[size_t((w.truth.height - 1 - row) * w.truth.width + x)] = uint8_t(k);
    }
  }
  return true;
}

// 72 readings (5 degrees apart), 0.05 rad half-angle, three rays across each cone (the shortest
// echo wins), 3 m maximum; twice.
void sense(const World& w, GlobalMap& map, const Pose2& pose) {
  const double step = w.truth.resolution_m * 0.5;
  for (int sweep = 0; sweep < 2; ++sweep) {
    for (int k = 0; k < 72; ++k) {
      SonarReading rd;
      rd.x_m = pose.x_m;
      rd.y_m = pose.y_m;
      rd.theta_rad = 2.0 * kPi * k / 72.0;
      rd.half_angle_rad = 0.05;
      rd.echo = false;
      double best = 3.0;
      for (double off : {-0.05, 0.0, 0.05}) {
        const double a = rd.theta_rad + off;
        for (double r = 0.0; r < best; r += step) {
          if (w.occupied(pose.x_m + r * std::cos(a), pose.y_m + r * std::sin(a))) {
            best = r;
            rd.echo = true;
            break;
          }
        }
      }
      rd.range_m = best;
      map.integrate_sonar(rd);
    }
  }
}

struct RunResult {
  bool done = false;
  int steps = 0;
  double distance_m = 0.0;
  AccuracyResult acc;
};

// With HM_WORLDS_OUT=DIR set, each run's map is exported to DIR/<world>-<explorer>/ for viewing.
RunResult explore(const World& w, Explorer& ex, const std::string& world_name) {
  MapConfig cfg;
  cfg.sonar.free_limit_m = 3.0;  // the idealised sonar has no specular loss
  GlobalMap map(cfg);
  RunResult run;
  Pose2 pose{w.start.x_m, w.start.y_m, 0.0};
  std::vector<Point2> trail{{pose.x_m, pose.y_m}};
  for (; run.steps < 1500; ++run.steps) {
    sense(w, map, pose);
    const ExploreStep s = ex.step(map, pose);
    if (std::getenv("HM_EXPLORER_TRACE") != nullptr) {
      std::printf("%s step %d pose %.2f %.2f -> %s\n", ex.name().c_str(), run.steps, pose.x_m,
                  pose.y_m, s.reason.c_str());
    }
    if (s.done) {
      run.done = true;
      break;
    }
    run.distance_m += std::hypot(s.waypoint.x_m - pose.x_m, s.waypoint.y_m - pose.y_m);
    pose.x_m = s.waypoint.x_m;
    pose.y_m = s.waypoint.y_m;
    trail.push_back(Point2{pose.x_m, pose.y_m});
    EXPECT_FALSE(w.occupied(pose.x_m, pose.y_m)) << ex.name() << " drove into a wall";
  }
  run.acc = score_map(map, w.truth, w.start);
  if (const char* out = std::getenv("HM_WORLDS_OUT")) {
    const std::string dir = std::string(out) + "/" + world_name + "-" + ex.name();
    std::filesystem::create_directories(dir);
    const IoResult r = export_all(map, dir, {estimated_trajectory(trail)});
    EXPECT_TRUE(r.ok) << r.error;
  }
  return run;
}

struct Case {
  const char* world;
  bool dfs;  // the DFS baseline needs ~2 steps per coarse cell: too slow for a unit test on
             // office_loop
};

class SharedWorlds : public ::testing::TestWithParam<Case> {};

TEST_P(SharedWorlds, FrontierAndDfsExplore) {
  World w;
  const Case c = GetParam();
  if (!load_world(std::string(HM_SHARED_DIR) + "/worlds/" + c.world + ".yaml", w)) {
    GTEST_SKIP() << "shared world " << c.world << " absent";
  }
  FrontierExplorerConfig fc;
  fc.robot_radius_m = 0.12;
  FrontierExplorer frontier(fc);
  DfsExplorerConfig dc;
  dc.coarse_cell_m = 0.25;
  DfsExplorer dfs(dc);
  std::vector<Explorer*> explorers{&frontier};
  if (c.dfs) {
    explorers.push_back(&dfs);
  }
  for (Explorer* ex : explorers) {
    const auto t0 = std::chrono::steady_clock::now();
    const RunResult r = explore(w, *ex, c.world);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf(
        "[ world    ] %-12s %-8s done=%d steps=%4d path=%6.1f m coverage=%.3f accuracy=%.3f "
        "occ_recall=%.3f occ_precision=%.3f walls_as_free=%.4f (%.0f ms)\n",
        c.world, ex->name().c_str(), r.done ? 1 : 0, r.steps, r.distance_m, r.acc.coverage,
        r.acc.accuracy, r.acc.occupied_recall, r.acc.occupied_precision, r.acc.walls_as_free, ms);
    EXPECT_TRUE(r.done) << ex->name();
    if (ex == &frontier) {
      EXPECT_GT(r.acc.coverage, 0.85);
      EXPECT_GT(r.acc.accuracy, 0.85);  // 5 cm cells against 1-2 cm truth: mixed wall cells
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Mapping, SharedWorlds,
                         ::testing::Values(Case{"thesis_room", true}, Case{"lab_square", true},
                                           Case{"office_loop", false}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return std::string(i.param.world);
                         });

}  // namespace
}  // namespace hm::mapping
