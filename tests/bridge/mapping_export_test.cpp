// Export: PGM/YAML read back with a tiny reader, counts PGM, PNG read back with libpng, CSV, JSON.
#include <gtest/gtest.h>
#include <png.h>

#include <array>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "hm/bridge/mapping/export.hpp"

namespace hm::mapping {
namespace {

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "hm_mapping_" + name;
}

struct Pgm {
  int w = 0;
  int h = 0;
  int maxval = 0;
  std::vector<uint8_t> px;
  uint8_t at(int col, int row) const { return px[size_t(row * w + col)]; }
};

Pgm read_pgm(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::string magic;
  Pgm p;
  f >> magic >> p.w >> p.h >> p.maxval;
  EXPECT_EQ(magic, "P5");
  f.get();  // the single whitespace after maxval
  p.px.resize(size_t(p.w * p.h));
  f.read(reinterpret_cast<char*>(p.px.data()), std::streamsize(p.px.size()));
  EXPECT_EQ(f.gcount(), std::streamsize(p.px.size()));
  EXPECT_EQ(f.peek(), EOF);
  return p;
}

std::map<std::string, std::string> read_yaml(const std::string& path) {
  std::ifstream f(path);
  std::map<std::string, std::string> kv;
  std::string line;
  while (std::getline(f, line)) {
    const size_t colon = line.find(':');
    if (colon == std::string::npos) {
      continue;
    }
    kv[line.substr(0, colon)] = line.substr(colon + 2);
  }
  return kv;
}

// A map with a known layout at negative coordinates: lower-left cell (-4, -3) occupied, top-right
// (1, 2) free, everything else unknown except (0, -3) free.
GlobalMap small_map() {
  GlobalMap map;
  map.add_logodds(Cell{-4, -3}, 3.0);
  map.add_logodds(Cell{1, 2}, -3.0);
  map.add_logodds(Cell{0, -3}, -3.0);
  map.set_count_code(Cell{-4, -3}, 15);
  map.set_count_code(Cell{1, 2}, 1);
  map.set_count_code(Cell{0, 0}, 8);
  return map;
}

TEST(Export, PgmYamlMapServerConventions) {
  const GlobalMap map = small_map();
  const ExportRegion region = export_region(map, 0);
  EXPECT_EQ(region.lo, (Cell{-4, -3}));
  EXPECT_EQ(region.hi, (Cell{1, 2}));
  const std::string pgm = temp_path("map.pgm");
  const std::string yaml = temp_path("map.yaml");
  const IoResult r = write_map_pgm_yaml(map, pgm, yaml, region);
  ASSERT_TRUE(r.ok) << r.error;
  const Pgm p = read_pgm(pgm);
  ASSERT_EQ(p.w, 6);
  ASSERT_EQ(p.h, 6);
  EXPECT_EQ(p.maxval, 255);
  EXPECT_EQ(p.at(0, 5), 0);    // lower-left pixel = cell (-4, -3), occupied
  EXPECT_EQ(p.at(5, 0), 254);  // top-right pixel = cell (1, 2), free
  EXPECT_EQ(p.at(4, 5), 254);  // cell (0, -3)
  int unknown = 0;
  for (uint8_t v : p.px) {
    unknown += v == 205 ? 1 : 0;
  }
  EXPECT_EQ(unknown, 36 - 3);
  const auto kv = read_yaml(yaml);
  EXPECT_EQ(kv.at("image"), "hm_mapping_map.pgm");
  EXPECT_EQ(std::stod(kv.at("resolution")), 0.05);
  EXPECT_EQ(kv.at("origin"), "[-0.2, -0.15, 0.0]");  // lower-left corner of cell (-4, -3)
  EXPECT_EQ(kv.at("negate"), "0");
  EXPECT_EQ(std::stod(kv.at("occupied_thresh")), 0.65);
  EXPECT_EQ(std::stod(kv.at("free_thresh")), 0.196);
  EXPECT_EQ(kv.at("mode"), "trinary");
}

// map_server's trinary rule applied to our PGM with our YAML thresholds gives back the classes.
TEST(Export, DecodesWithMapServerTrinaryRule) {
  GlobalMap map = small_map();
  map.add_logodds(Cell{-1, 0}, 0.3);  // seen but still unknown
  const ExportRegion region = export_region(map, 1);
  ASSERT_TRUE(write_map_pgm_yaml(map, temp_path("rule.pgm"), temp_path("rule.yaml"), region).ok);
  const Pgm p = read_pgm(temp_path("rule.pgm"));
  const auto kv = read_yaml(temp_path("rule.yaml"));
  const double occ = std::stod(kv.at("occupied_thresh"));
  const double fre = std::stod(kv.at("free_thresh"));
  for (int row = 0; row < p.h; ++row) {
    for (int col = 0; col < p.w; ++col) {
      const double prob = (255.0 - p.at(col, row)) / 255.0;
      const CellClass decoded =
          prob > occ ? CellClass::Occupied : (prob < fre ? CellClass::Free : CellClass::Unknown);
      const Cell c{region.lo.x + col, region.hi.y - row};
      ASSERT_EQ(decoded, map.cell_class(c)) << c.x << "," << c.y;
    }
  }
}

// The nav2 map_server fixture testmap.pgm is what we write for its expected grid, byte for byte.
TEST(Export, MatchesNav2FixtureBytes) {
  const std::string dir =
      std::string(HM_SHARED_DIR) + "/cases/external/ros-mapserver-testmaps/nav2_map_server/";
  std::ifstream expected(dir + "expected_testmap_grid.txt");
  std::ifstream fixture(dir + "testmap.pgm", std::ios::binary);
  if (!expected || !fixture) {
    GTEST_SKIP() << "shared fixtures absent";
  }
  GlobalMap map;
  std::string line;
  int32_t y = 0;
  while (std::getline(expected, line)) {
    if (line.empty() || line[0] == '#') {
      continue;
    }
    std::istringstream row(line);
    int v = 0;
    for (int32_t x = 0; row >> v; ++x) {
      if (v != -1) {
        map.add_logodds(Cell{x, y}, v == 100 ? 3.0 : -3.0);
      }
    }
    ++y;  // first data line = bottom row
  }
  ASSERT_EQ(y, 10);
  const std::string out = temp_path("nav2.pgm");
  ASSERT_TRUE(
      write_map_pgm_yaml(map, out, temp_path("nav2.yaml"), ExportRegion{{0, 0}, {9, 9}}).ok);
  std::ifstream mine(out, std::ios::binary);
  const std::string a((std::istreambuf_iterator<char>(mine)), std::istreambuf_iterator<char>());
  const std::string b((std::istreambuf_iterator<char>(fixture)), std::istreambuf_iterator<char>());
  EXPECT_EQ(a, b);
}

TEST(Export, ErrorNamesTheFile) {
  const GlobalMap map = small_map();
  const IoResult r = write_map_pgm_yaml(map, "/nonexistent-dir/x.pgm", "/nonexistent-dir/x.yaml",
                                        export_region(map));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("/nonexistent-dir/x.pgm"), std::string::npos);
}

TEST(Export, CountsPgm) {
  const GlobalMap map = small_map();
  const std::string path = temp_path("counts.pgm");
  ASSERT_TRUE(write_counts_pgm(map, path, export_region(map, 0)).ok);
  const Pgm p = read_pgm(path);
  EXPECT_EQ(p.at(0, 5), 0);          // code 15 = count 14: black
  EXPECT_EQ(p.at(5, 0), 254);        // code 1 = count 0: white
  EXPECT_EQ(p.at(4, 2), 254 - 127);  // cell (0, 0): code 8 = count 7 -> 254 - 7 * 254 / 14
  EXPECT_EQ(p.at(1, 1), 205);        // never observed
}

TEST(Export, PngReadsBackWithLibpng) {
  GlobalMap map = small_map();
  map.add_logodds(Cell{-4, 2}, -3.0);  // a free cell far from the marks
  const std::string path = temp_path("map.png");
  const ExportRegion region = export_region(map, 0);
  // Estimated trajectory from the centre of (0,-3) to the centre of (1, 2).
  const std::vector<Trajectory> traj = {
      estimated_trajectory({{0.025, -0.125}, {0.075, 0.125}}),
  };
  Frontier f;
  f.cells = {Cell{-1, 1}};
  const std::vector<Frontier> fs{f};
  ASSERT_TRUE(write_map_png(map, path, region, traj, &fs, 10).ok);
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  ASSERT_NE(png_image_begin_read_from_file(&img, path.c_str()), 0) << img.message;
  img.format = PNG_FORMAT_RGB;
  std::vector<uint8_t> buf(PNG_IMAGE_SIZE(img));
  ASSERT_NE(png_image_finish_read(&img, nullptr, buf.data(), 0, nullptr), 0) << img.message;
  ASSERT_EQ(img.width, 60u);
  ASSERT_EQ(img.height, 60u);
  auto px = [&](int x, int y) {
    const size_t i = size_t((y * 60 + x) * 3);
    return std::array<int, 3>{buf[i], buf[i + 1], buf[i + 2]};
  };
  EXPECT_EQ(px(2, 57), (std::array<int, 3>{0, 0, 0}));         // occupied lower-left cell
  EXPECT_EQ(px(1, 1), (std::array<int, 3>{255, 255, 255}));    // free top-left cell (-4, 2)
  EXPECT_EQ(px(15, 15), (std::array<int, 3>{205, 205, 205}));  // unknown (-3, 1)
  EXPECT_EQ(px(35, 15), (std::array<int, 3>{30, 110, 255}));   // frontier cell (-1, 1)
  EXPECT_EQ(px(45, 55), (std::array<int, 3>{220, 0, 0}));      // start disc at cell (0, -3) centre
  EXPECT_EQ(px(55, 5), (std::array<int, 3>{220, 0, 0}));       // end square at cell (1, 2) centre
}

TEST(Export, CellsCsv) {
  const GlobalMap map = small_map();
  const std::string path = temp_path("cells.csv");
  ASSERT_TRUE(write_cells_csv(map, path, CsvLayer::Counts).ok);
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(ss.str(), "x,y,value\n-4,-3,14\n0,0,7\n1,2,0\n");
  ASSERT_TRUE(write_cells_csv(map, path, CsvLayer::Occupancy).ok);
  std::ifstream g(path);
  std::stringstream s2;
  s2 << g.rdbuf();
  EXPECT_EQ(s2.str(), "x,y,value\n-4,-3,0.9526\n0,-3,0.0474\n1,2,0.0474\n");
}

TEST(Export, JsonReport) {
  JsonReport rep;
  rep.set("coverage", 0.5);
  rep.set("collisions", 3);
  rep.set("exploration_done", true);
  rep.set("explorer", "frontier");
  const std::string path = temp_path("report.json");
  ASSERT_TRUE(rep.write(path).ok);
  std::ifstream f(path);
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_EQ(j.at("coverage").get<double>(), 0.5);
  EXPECT_EQ(j.at("collisions").get<int>(), 3);
  EXPECT_TRUE(j.at("exploration_done").get<bool>());
  EXPECT_EQ(j.at("explorer").get<std::string>(), "frontier");
  EXPECT_EQ(rep.json().begin().key(), "coverage");  // insertion order kept
}

TEST(Export, ExportAllWritesEveryFile) {
  const GlobalMap map = small_map();
  const std::string dir = ::testing::TempDir();
  ASSERT_TRUE(export_all(map, dir, {true_trajectory({{0.0, 0.0}, {0.05, 0.05}})}).ok);
  for (const char* name : {"map.pgm", "map.yaml", "map.png", "counts.pgm", "cells.csv"}) {
    std::ifstream f(dir + "/" + name);
    EXPECT_TRUE(f.good()) << name;
  }
}

}  // namespace
}  // namespace hm::mapping
