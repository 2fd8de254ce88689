// The committed worlds in host_sim/worlds/ are exactly what tools/gen-worlds.py produces, they load
// with the advertised sizes and start poses, and every one has its start clear of the walls and
// walls that close around it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "hm/sim/world.hpp"

namespace fs = std::filesystem;

namespace {
const std::string kSrc = HM_SOURCE_DIR;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// True when the open cells 8-connected to the start never reach the map's edge cells.
bool enclosed(const hm::sim::World& w) {
  int sx = 0, sy = 0;
  if (!w.cell_of(w.start()->x_m, w.start()->y_m, sx, sy)) return false;
  const int width = w.width_cells(), height = w.height_cells();
  std::vector<uint8_t> seen(static_cast<size_t>(width) * static_cast<size_t>(height), 0);
  std::vector<std::pair<int, int>> todo{{sx, sy}};
  seen[static_cast<size_t>(sy) * static_cast<size_t>(width) + static_cast<size_t>(sx)] = 1;
  while (!todo.empty()) {
    const auto [x, y] = todo.back();
    todo.pop_back();
    if (x == 0 || y == 0 || x == width - 1 || y == height - 1) return false;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const size_t i =
            static_cast<size_t>(y + dy) * static_cast<size_t>(width) + static_cast<size_t>(x + dx);
        if (seen[i] || w.is_solid(x + dx, y + dy)) continue;
        seen[i] = 1;
        todo.emplace_back(x + dx, y + dy);
      }
  }
  return true;
}
}  // namespace

TEST(GenWorlds, RegeneratingGivesIdenticalBytes) {
  if (std::system("python3 --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "no python3";
  const fs::path tmp = fs::temp_directory_path() / ("hm_gen_worlds_" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  const std::string cmd = "python3 " + kSrc + "/tools/gen-worlds.py --out " + tmp.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  int files = 0;
  for (const auto& e : fs::directory_iterator(tmp)) {
    const fs::path committed = fs::path(kSrc) / "host_sim/worlds" / e.path().filename();
    ASSERT_TRUE(fs::exists(committed)) << committed << " is not committed";
    EXPECT_TRUE(slurp(e.path()) == slurp(committed)) << committed << " differs from the script";
    ++files;
  }
  EXPECT_EQ(files, 28);  // 14 worlds, a PGM and a YAML each
  fs::remove_all(tmp);
}

TEST(GenWorlds, OwnWorldsLoad) {
  struct Case {
    const char* name;
    int w, h;
    double res;
  };
  // Interiors 3.05 x 4.59, 3 x 3 and 10 x 7 m inside 8 cm walls.
  for (const Case& c : {Case{"thesis_room", 321, 475, 0.01}, Case{"lab_arena", 316, 316, 0.01},
                        Case{"corridor_loop", 508, 358, 0.02}}) {
    const hm::sim::World w = hm::sim::load_world(kSrc + "/host_sim/worlds/" + c.name + ".yaml");
    EXPECT_EQ(w.width_cells(), c.w) << c.name;
    EXPECT_EQ(w.height_cells(), c.h) << c.name;
    EXPECT_DOUBLE_EQ(w.resolution_m(), c.res);
    ASSERT_TRUE(w.start().has_value());
    EXPECT_TRUE(w.disc_free(w.start()->x_m, w.start()->y_m, 0.12)) << c.name;
    EXPECT_EQ(w.count(-1), 0u);
  }
  const hm::sim::World lab = hm::sim::load_world(kSrc + "/host_sim/worlds/lab_arena.yaml");
  EXPECT_EQ(lab.lights().size(), 1u);
  EXPECT_EQ(lab.tapes().size(), 4u);
}

TEST(GenWorlds, EnclosedFindsAGapInTheWalls) {
  std::vector<int16_t> cells(20 * 20, hm::sim::kCellFree);
  for (int i = 0; i < 20; ++i)
    for (const int k : {i * 20 + 5, i * 20 + 14, 5 * 20 + i, 14 * 20 + i})
      cells[static_cast<size_t>(k)] = hm::sim::kCellOccupied;
  hm::sim::World closed(20, 20, 0.1, hm::sim::Pose2{}, cells);
  closed.set_start(hm::sim::Pose2{1.0, 1.0, 0.0});
  EXPECT_TRUE(enclosed(closed));
  cells[static_cast<size_t>(14 * 20 + 9)] = hm::sim::kCellFree;  // one cell missing in a wall
  hm::sim::World open(20, 20, 0.1, hm::sim::Pose2{}, cells);
  open.set_start(hm::sim::Pose2{1.0, 1.0, 0.0});
  EXPECT_FALSE(enclosed(open));
  cells[static_cast<size_t>(14 * 20 + 9)] = hm::sim::kCellOccupied;
  cells[static_cast<size_t>(14 * 20 + 14)] = hm::sim::kCellFree;  // a corner cell: a diagonal gap
  hm::sim::World corner(20, 20, 0.1, hm::sim::Pose2{}, cells);
  corner.set_start(hm::sim::Pose2{1.0, 1.0, 0.0});
  EXPECT_FALSE(enclosed(corner));
}

TEST(GenWorlds, EveryWorldHasAClearStartInsideClosedWalls) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(fs::path(kSrc) / "host_sim/worlds")) {
    if (e.path().extension() != ".yaml") continue;
    const std::string name = e.path().stem().string();
    names.insert(name);
    const hm::sim::World w = hm::sim::load_world(e.path().string());
    EXPECT_LE(w.width_cells(), 1000) << name;
    EXPECT_LE(w.height_cells(), 1000) << name;
    ASSERT_TRUE(w.start().has_value()) << name;
    EXPECT_TRUE(w.disc_free(w.start()->x_m, w.start()->y_m, 0.3)) << name;
    EXPECT_TRUE(enclosed(w)) << name << ": the walls around the start have a gap";
    EXPECT_EQ(w.count(-1), 0u) << name;
  }
  const std::set<std::string> want{
      "angled_walls",        "apartment",   "cave",       "clutter_legs", "corridor_loop",
      "corridor_loop_large", "door_rooms",  "lab_arena",  "long_lab",     "maze",
      "narrow_passages",     "rooms_doors", "round_room", "thesis_room"};
  EXPECT_EQ(names, want);
}
