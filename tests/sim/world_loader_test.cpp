// World loader: shared worlds, map_server fixtures (against their PROVENANCE expectations), image
// formats, bad files with exact messages, coordinate transforms and ray casting.
#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hm/sim/rng.hpp"
#include "hm/sim/sim_error.hpp"
#include "hm/sim/world.hpp"

namespace fs = std::filesystem;
using hm::sim::Image;
using hm::sim::load_image;
using hm::sim::load_world;
using hm::sim::Pose2;
using hm::sim::SimError;
using hm::sim::World;

namespace {

const std::string kShared = HM_SHARED_DIR;
const std::string kFixtures = kShared + "/cases/external/ros-mapserver-testmaps";
const std::string kReal = kShared + "/cases/external/ros-maps-real";

bool have_shared() {
  return fs::is_directory(kShared);
}

fs::path temp_dir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("hm_world_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void write_file(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

std::string yaml_for(
    const std::string& image, const std::string& extra = "",
    const std::string& thresholds = "occupied_thresh: 0.65\nfree_thresh: 0.196\n") {
  return "image: " + image + "\nresolution: 0.1\norigin: [2.0, 3.0, 1.0]\nnegate: 0\n" +
         thresholds + extra;
}

// Expected grid file: '#' comments, then rows of ints, FIRST row = bottom image row.
std::vector<std::vector<int>> read_expected(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<int>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::vector<int> row;
    int v;
    while (s >> v) row.push_back(v);
    rows.push_back(row);
  }
  return rows;
}

void expect_grid(const World& w, const std::vector<std::vector<int>>& rows,
                 const std::string& what) {
  ASSERT_EQ(rows.size(), static_cast<size_t>(w.height_cells())) << what;
  for (size_t iy = 0; iy < rows.size(); ++iy) {
    ASSERT_EQ(rows[iy].size(), static_cast<size_t>(w.width_cells())) << what;
    for (size_t ix = 0; ix < rows[iy].size(); ++ix)
      EXPECT_EQ(w.cell(static_cast<int>(ix), static_cast<int>(iy)), rows[iy][ix])
          << what << " cell (" << ix << ", " << iy << ")";
  }
}

// Independent reference: the PROVENANCE rule for one gray level.
int reference_trinary(double gray, double occ, double fre, bool negate) {
  const double avg = negate ? 255.0 - gray : gray;
  const double p = (255.0 - avg) / 255.0;
  return p > occ ? 100 : (p < fre ? 0 : -1);
}

// Minimal independent P5 reader for files written with plain headers (shared worlds).
std::vector<uint8_t> read_p5(const std::string& path, int& w, int& h) {
  std::ifstream in(path, std::ios::binary);
  std::string magic;
  int maxval;
  in >> magic;
  while (in.peek() == '\n' || in.peek() == ' ') in.get();
  while (in.peek() == '#') {
    std::string c;
    std::getline(in, c);
  }
  in >> w >> h >> maxval;
  in.get();
  std::vector<uint8_t> px(static_cast<size_t>(w) * static_cast<size_t>(h));
  in.read(reinterpret_cast<char*>(px.data()), static_cast<std::streamsize>(px.size()));
  return px;
}

}  // namespace

TEST(WorldLoader, SharedWorldsMatchTheirPixels) {
  if (!have_shared()) GTEST_SKIP() << "no " << kShared;
  struct Case {
    const char* name;
    int w, h;
    double res;
    Pose2 start;
  };
  const Case cases[] = {{"thesis_room", 305, 459, 0.01, {1.5, 1.0, 1.571}},
                        {"lab_square", 300, 300, 0.01, {0.6, 1.5, 0.0}},
                        {"office_loop", 600, 400, 0.02, {1.0, 1.0, 0.0}}};
  for (const Case& c : cases) {
    const std::string base = kShared + "/worlds/" + c.name;
    const World w = load_world(base + ".yaml");
    EXPECT_EQ(w.width_cells(), c.w) << c.name;
    EXPECT_EQ(w.height_cells(), c.h) << c.name;
    EXPECT_DOUBLE_EQ(w.resolution_m(), c.res) << c.name;
    ASSERT_TRUE(w.start().has_value()) << c.name;
    EXPECT_DOUBLE_EQ(w.start()->x_m, c.start.x_m);
    EXPECT_DOUBLE_EQ(w.start()->y_m, c.start.y_m);
    EXPECT_DOUBLE_EQ(w.start()->theta_rad, c.start.theta_rad);
    int pw = 0, ph = 0;
    const std::vector<uint8_t> px = read_p5(base + ".pgm", pw, ph);
    ASSERT_EQ(pw, c.w);
    ASSERT_EQ(ph, c.h);
    size_t mismatches = 0;
    for (int row = 0; row < ph; ++row)
      for (int col = 0; col < pw; ++col)
        if (w.cell(col, ph - 1 - row) !=
            reference_trinary(px[static_cast<size_t>(row * pw + col)], 0.65, 0.196, false))
          ++mismatches;
    EXPECT_EQ(mismatches, 0u) << c.name;
    EXPECT_EQ(w.count(100) + w.count(0) + w.count(-1), static_cast<size_t>(c.w * c.h));
    EXPECT_TRUE(w.is_solid(0, 0)) << c.name << ": 8 cm walls at the border";
    EXPECT_FALSE(w.point_solid(c.start.x_m, c.start.y_m));
  }
}

TEST(WorldLoader, MapServerFixturesDecodeToExpectedGrids) {
  if (!have_shared()) GTEST_SKIP() << "no " << kShared;
  const fs::path tmp = temp_dir("fixtures");
  struct Case {
    std::string yaml_dir, image, expected, thresholds;
  };
  const std::string ros1 = kFixtures + "/ros1_map_server/";
  const std::string nav2 = kFixtures + "/nav2_map_server/";
  const std::string def = "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
  const Case cases[] = {
      {ros1, ros1 + "testmap.png", ros1 + "expected_testmap_grid.txt", def},
      {ros1, ros1 + "testmap.bmp", ros1 + "expected_testmap_grid.txt", def},
      {ros1, ros1 + "testmap.png", ros1 + "expected_testmap_grid.txt",
       "occupied_thresh: 0.65\nfree_thresh: 0.1\n"},  // the upstream utest's thresholds
      {nav2, nav2 + "testmap.pgm", nav2 + "expected_testmap_grid.txt", def},
      {nav2, nav2 + "testmap.png", nav2 + "expected_testmap_grid.txt", def},
      {nav2, nav2 + "testmap.bmp", nav2 + "expected_testmap_grid.txt", def},
      {ros1, ros1 + "spectrum.png", ros1 + "expected_spectrum_trinary_occ0.65_free0.1.txt",
       "occupied_thresh: 0.65\nfree_thresh: 0.1\n"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const fs::path y = tmp / ("case" + std::to_string(k++) + ".yaml");
    write_file(y, yaml_for(c.image, "", c.thresholds));
    const World w = load_world(y.string());
    expect_grid(w, read_expected(c.expected), c.image);
  }
  // The fixtures' own yamls: origin, resolution and the negate case.
  const World t1 = load_world(ros1 + "testmap.yaml");
  EXPECT_DOUBLE_EQ(t1.resolution_m(), 0.1);
  EXPECT_DOUBLE_EQ(t1.origin().x_m, 2.0);
  EXPECT_DOUBLE_EQ(t1.origin().y_m, 3.0);
  EXPECT_DOUBLE_EQ(t1.origin().theta_rad, 1.0);
  expect_grid(t1, read_expected(ros1 + "expected_testmap_grid.txt"), "ros1 testmap.yaml");
  const World n1 = load_world(nav2 + "testmap.yaml");
  expect_grid(n1, read_expected(nav2 + "expected_testmap_grid.txt"), "nav2 testmap.yaml");
  const World t2 = load_world(ros1 + "testmap2.yaml");
  EXPECT_TRUE(t2.negate());
  EXPECT_DOUBLE_EQ(t2.origin().x_m, -2.0);
  EXPECT_DOUBLE_EQ(t2.origin().theta_rad, -1.0);
  expect_grid(t2, read_expected(ros1 + "expected_testmap2_grid.txt"), "testmap2");
  fs::remove_all(tmp);
}

TEST(WorldLoader, SpectrumCountsAndRawMode) {
  if (!have_shared()) GTEST_SKIP() << "no " << kShared;
  const fs::path tmp = temp_dir("spectrum");
  const std::string img = kFixtures + "/ros1_map_server/spectrum.png";
  write_file(tmp / "t.yaml", yaml_for(img, "", "occupied_thresh: 0.65\nfree_thresh: 0.1\n"));
  const World t = load_world((tmp / "t.yaml").string());
  EXPECT_EQ(t.count(100), 90u);  // upstream testMapMode
  EXPECT_EQ(t.count(0), 26u);
  EXPECT_EQ(t.count(-1), 140u);
  write_file(tmp / "r.yaml",
             yaml_for(img, "mode: raw\n", "occupied_thresh: 0.65\nfree_thresh: 0.1\n"));
  const World r = load_world((tmp / "r.yaml").string());
  std::vector<int> seen(256, 0);
  for (int16_t v : r.cells()) {
    ASSERT_GE(v, 0);
    ASSERT_LE(v, 255);
    ++seen[static_cast<size_t>(v)];
  }
  for (int v = 0; v < 256; ++v) EXPECT_EQ(seen[static_cast<size_t>(v)], 1) << "raw value " << v;
  // Scale mode: free/occupied as trinary, values in between from 1 to 99.
  write_file(tmp / "s.yaml",
             yaml_for(img, "mode: scale\n", "occupied_thresh: 0.65\nfree_thresh: 0.1\n"));
  const World s = load_world((tmp / "s.yaml").string());
  EXPECT_EQ(s.count(100), 90u);
  EXPECT_EQ(s.count(0), 26u);
  EXPECT_EQ(s.count(-1), 0u);
  for (int16_t v : s.cells()) EXPECT_TRUE(v == 0 || v == 100 || (v >= 1 && v <= 99));
  fs::remove_all(tmp);
}

TEST(WorldLoader, TenByTenAndRealMapsCounts) {
  if (!have_shared()) GTEST_SKIP() << "no " << kShared;
  struct Case {
    std::string yaml;
    int w, h;
    size_t occ, fre, unk;
  };
  const Case cases[] = {
      {kFixtures + "/costmap_TenByTen/TenByTen.yaml", 10, 10, 20, 78, 2},
      {kReal + "/turtlebot3_world/map.yaml", 384, 384, 795, 7939, 138722},
      {kReal + "/nav2_tb3_sandbox/tb3_sandbox.yaml", 384, 384, 870, 7903, 138683},
      {kReal + "/nav2_depot/depot.yaml", 604, 307, 5947, 179481, 0},
      {kReal + "/nav2_warehouse/warehouse.yaml", 1006, 1674, 30951, 1422292, 230801},
      {kReal + "/roomba_lse_arena/lse_arena.yaml", 80, 60, 345, 4455, 0},
  };
  for (const Case& c : cases) {
    const World w = load_world(c.yaml);
    EXPECT_EQ(w.width_cells(), c.w) << c.yaml;
    EXPECT_EQ(w.height_cells(), c.h) << c.yaml;
    EXPECT_EQ(w.count(100), c.occ) << c.yaml;
    EXPECT_EQ(w.count(0), c.fre) << c.yaml;
    EXPECT_EQ(w.count(-1), c.unk) << c.yaml;
  }
  const World tb3 = load_world(kReal + "/turtlebot3_world/map.yaml");
  EXPECT_DOUBLE_EQ(tb3.origin().x_m, -10.0);
  EXPECT_DOUBLE_EQ(tb3.origin().y_m, -10.0);
}

TEST(WorldLoader, ImageFormatsDecodeAlike) {
  // The same 4x3 picture as P5, P2, 16-bit P5, 16-bit P2, P6, gray PNG, gray+alpha PNG, RGB PNG.
  const fs::path tmp = temp_dir("formats");
  const uint8_t g[12] = {0, 10, 100, 160, 200, 205, 210, 250, 254, 255, 51, 179};
  std::string p5 = "P5\n# c\n4 3\n255\n", p2 = "P2\n4 3\n255\n", p5w = "P5 4 3 65535\n",
              p2w = "P2\n4 3\n65535\n", p6 = "P6\n4 3\n255\n";
  for (uint8_t v : g) {
    p5.push_back(static_cast<char>(v));
    p2 += std::to_string(v) + " ";
    const unsigned w16 = v * 257u;  // exact 16-bit counterpart
    p5w.push_back(static_cast<char>(w16 >> 8));
    p5w.push_back(static_cast<char>(w16 & 0xff));
    p2w += std::to_string(w16) + "\n";
    for (int c = 0; c < 3; ++c) p6.push_back(static_cast<char>(v));
  }
  write_file(tmp / "a.pgm", p5);
  write_file(tmp / "b.pgm", p2);
  write_file(tmp / "c.pgm", p5w);
  write_file(tmp / "d.pgm", p2w);
  write_file(tmp / "e.ppm", p6);
  auto write_png = [&](const fs::path& p, uint32_t format, int channels) {
    png_image img;
    std::memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    img.width = 4;
    img.height = 3;
    img.format = format;
    std::vector<uint8_t> buf;
    for (uint8_t v : g) {
      for (int c = 0; c < channels; ++c) buf.push_back(v);
      if (format & PNG_FORMAT_FLAG_ALPHA) buf.push_back(255);
    }
    ASSERT_TRUE(png_image_write_to_file(&img, p.c_str(), 0, buf.data(), 0, nullptr));
  };
  write_png(tmp / "f.png", PNG_FORMAT_GRAY, 1);
  write_png(tmp / "g.png", PNG_FORMAT_GA, 1);
  write_png(tmp / "h.png", PNG_FORMAT_RGB, 3);
  for (const char* f : {"a.pgm", "b.pgm", "c.pgm", "d.pgm", "e.ppm", "f.png", "g.png", "h.png"}) {
    write_file(tmp / (std::string(f) + ".yaml"), yaml_for(f));
    const World w = load_world((tmp / (std::string(f) + ".yaml")).string());
    ASSERT_EQ(w.width_cells(), 4) << f;
    ASSERT_EQ(w.height_cells(), 3) << f;
    const bool alpha = std::string(f) == "g.png";  // alpha 255 averaged in as a 4th channel
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 4; ++col) {
        const double v = g[row * 4 + col];
        EXPECT_EQ(w.cell(col, 2 - row),
                  reference_trinary(alpha ? (3.0 * v + 255.0) / 4.0 : v, 0.65, 0.196, false))
            << f << " pixel " << col << "," << row;
      }
  }
  // Alpha is averaged in (trinary): an opaque-alpha pixel of 160 reads (160*3 + 255) / 4 = 183.75
  // in an RGBA image, i.e. p = 0.279 -> unknown, while 0 reads 63.75 -> p = 0.75 -> occupied.
  const Image ga = load_image((tmp / "g.png").string());
  EXPECT_EQ(ga.channels, 2);
  EXPECT_DOUBLE_EQ(ga.data[2 * 3], 160.0);
  EXPECT_DOUBLE_EQ(ga.data[2 * 3 + 1], 255.0);
  fs::remove_all(tmp);
}

TEST(WorldLoader, BadFilesGiveExactErrors) {
  const fs::path tmp = temp_dir("bad");
  const std::string d = tmp.string() + "/";
  write_file(tmp / "ok.pgm", std::string("P5\n2 2\n255\n") + std::string(4, '\xfe'));
  write_file(tmp / "short.pgm", std::string("P5\n2 2\n255\n") + std::string(3, '\xfe'));
  write_file(tmp / "long.pgm", std::string("P5\n2 2\n255\n") + std::string(6, '\xfe'));
  write_file(tmp / "pic.gif", "GIF89a\x02\x00\x02\x00");
  write_file(tmp / "badmax.pgm", std::string("P5\n2 2\n70000\n") + std::string(8, '\0'));
  write_file(tmp / "bad.png", std::string("\x89PNG\r\n\x1a\n", 8) + "garbage");
  struct Case {
    const char* name;
    std::string yaml;  // empty: do not create the file
    std::string file;
    std::string problem;
  };
  const std::string good_tail =
      "resolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
      "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
  const Case cases[] = {
      {"missing.yaml", "", d + "missing.yaml", "cannot open file"},
      {"syntax.yaml", "image: [ok.pgm\n", d + "syntax.yaml",
       "bad YAML: end of sequence flow not found (line 2)"},
      {"noimage.yaml", good_tail, d + "noimage.yaml", "missing key 'image'"},
      {"nores.yaml",
       "image: ok.pgm\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
       "free_thresh: 0.196\n",
       d + "nores.yaml", "missing key 'resolution'"},
      {"negres.yaml",
       "image: ok.pgm\nresolution: -0.1\norigin: [0, 0, 0]\nnegate: 0\n"
       "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
       d + "negres.yaml", "bad value for 'resolution': expected a positive number (m/cell)"},
      {"textres.yaml",
       "image: ok.pgm\nresolution: fine\norigin: [0, 0, 0]\nnegate: 0\n"
       "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
       d + "textres.yaml", "bad value for 'resolution': expected a positive number (m/cell)"},
      {"origin2.yaml",
       "image: ok.pgm\nresolution: 0.1\norigin: [0, 0]\nnegate: 0\n"
       "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
       d + "origin2.yaml", "bad value for 'origin': expected [x, y, yaw]"},
      {"negate.yaml",
       "image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 2\n"
       "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
       d + "negate.yaml", "bad value for 'negate': expected 0 or 1"},
      {"occ.yaml",
       "image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
       "occupied_thresh: 1.5\nfree_thresh: 0.196\n",
       d + "occ.yaml", "bad value for 'occupied_thresh': expected a number in [0, 1]"},
      {"order.yaml",
       "image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
       "occupied_thresh: 0.2\nfree_thresh: 0.5\n",
       d + "order.yaml", "bad value for 'free_thresh': above occupied_thresh"},
      {"mode.yaml", "image: ok.pgm\n" + good_tail + "mode: fancy\n", d + "mode.yaml",
       "bad value for 'mode': expected trinary, scale or raw, got 'fancy'"},
      {"noimg.yaml", "image: nothere.png\n" + good_tail, d + "nothere.png",
       "cannot open image file (image of " + d + "noimg.yaml)"},
      {"short.yaml", "image: short.pgm\n" + good_tail, d + "short.pgm",
       "truncated image: expected 4 bytes of pixel data, got 3 (image of " + d + "short.yaml)"},
      {"long.yaml", "image: long.pgm\n" + good_tail, d + "long.pgm",
       "size mismatch: header says 2x2 (4 bytes) but the file has 6 bytes of pixel data (image "
       "of " +
           d + "long.yaml)"},
      {"gif.yaml", "image: pic.gif\n" + good_tail, d + "pic.gif",
       "unsupported image format (not PGM/PPM, PNG or BMP) (image of " + d + "gif.yaml)"},
      {"badmax.yaml", "image: badmax.pgm\n" + good_tail, d + "badmax.pgm",
       "bad maxval 70000 (must be 1..65535) (image of " + d + "badmax.yaml)"},
      {"outside.yaml", "image: ok.pgm\n" + good_tail + "start: [0.5, 0.1, 0]\n", d + "outside.yaml",
       "start pose (0.500, 0.100) is outside the map"},
      {"startbad.yaml", "image: ok.pgm\n" + good_tail + "start: [0.1, 0.1]\n", d + "startbad.yaml",
       "bad value for 'start': expected [x, y, theta]"},
  };
  for (const Case& c : cases) {
    if (!c.yaml.empty()) write_file(tmp / c.name, c.yaml);
    try {
      load_world(d + c.name);
      ADD_FAILURE() << c.name << " loaded";
    } catch (const SimError& e) {
      EXPECT_EQ(e.file(), c.file) << c.name;
      EXPECT_EQ(e.problem(), c.problem) << c.name;
      EXPECT_EQ(std::string(e.what()), c.file + ": " + c.problem) << c.name;
    }
  }
  // A PNG with a good signature but garbage after it: the message names the file and libpng's
  // complaint (wording is libpng's, so only the prefix is checked).
  write_file(tmp / "png.yaml", "image: bad.png\n" + good_tail);
  try {
    load_world(d + "png.yaml");
    ADD_FAILURE() << "bad.png loaded";
  } catch (const SimError& e) {
    EXPECT_EQ(e.file(), d + "bad.png");
    EXPECT_EQ(e.problem().rfind("bad PNG: ", 0), 0u) << e.problem();
  }
  // Start inside a wall: 3x1 map, the middle cell occupied.
  write_file(tmp / "wall.pgm", std::string("P5\n3 1\n255\n\xfe\x00\xfe", 14));
  write_file(tmp / "wall.yaml", "image: wall.pgm\n" + good_tail + "start: [0.15, 0.05, 0]\n");
  try {
    load_world(d + "wall.yaml");
    ADD_FAILURE() << "wall.yaml loaded";
  } catch (const SimError& e) {
    EXPECT_EQ(e.problem(), "start pose (0.150, 0.050) is inside a wall");
  }
  fs::remove_all(tmp);
}

TEST(WorldLoader, InvalidImageFixtureFailsCleanly) {
  if (!have_shared()) GTEST_SKIP() << "no " << kShared;
  const std::string y = kFixtures + "/nav2_map_server/invalid_image.yaml";
  try {
    load_world(y);
    ADD_FAILURE() << "invalid_image.yaml loaded";
  } catch (const SimError& e) {
    EXPECT_EQ(e.file(), kFixtures + "/nav2_map_server/invalid.png");
    EXPECT_EQ(e.problem(), "cannot open image file (image of " + y + ")");
  }
}

TEST(World, TransformsAndCellsWithRotatedOrigin) {
  // 4x2 map, origin at (1, 2) rotated 90 degrees: map +x is world +y.
  std::vector<int16_t> cells(8, 0);
  cells[1 * 4 + 3] = 100;  // top-right cell (ix 3, iy 1)
  const World w(4, 2, 0.5, Pose2{1.0, 2.0, M_PI / 2}, cells);
  double x, y;
  w.map_to_world(1.75, 0.75, x, y);  // centre of cell (3, 1)
  EXPECT_NEAR(x, 1.0 - 0.75, 1e-12);
  EXPECT_NEAR(y, 2.0 + 1.75, 1e-12);
  int ix, iy;
  EXPECT_TRUE(w.cell_of(x, y, ix, iy));
  EXPECT_EQ(ix, 3);
  EXPECT_EQ(iy, 1);
  EXPECT_TRUE(w.point_solid(x, y));
  EXPECT_FALSE(w.cell_of(5.0, 5.0, ix, iy));
  EXPECT_TRUE(w.point_solid(5.0, 5.0)) << "outside the map is wall";
}

TEST(World, RaycastMatchesAnalyticDistance) {
  // 100x100 cells of 1 cm, a vertical wall occupying columns 70..79.
  std::vector<int16_t> cells(100 * 100, 0);
  for (int iy = 0; iy < 100; ++iy)
    for (int ix = 70; ix < 80; ++ix) cells[static_cast<size_t>(iy * 100 + ix)] = 100;
  const World w(100, 100, 0.01, Pose2{}, cells);
  for (double deg : {0.0, 10.0, -25.0, 40.0}) {
    const double a = deg * M_PI / 180.0;
    const auto h = w.raycast(0.205, 0.503, a, 2.0);
    ASSERT_TRUE(h.hit) << deg;
    EXPECT_NEAR(h.range_m, (0.70 - 0.205) / std::cos(a), 1e-9) << deg;
    EXPECT_NEAR(h.normal_x, -1.0, 1e-9) << deg;
    EXPECT_NEAR(h.normal_y, 0.0, 1e-9) << deg;
  }
  EXPECT_FALSE(w.raycast(0.205, 0.503, 0.0, 0.4).hit) << "wall beyond max range";
  const auto back = w.raycast(0.205, 0.503, M_PI, 2.0);  // hits the map border at x = 0
  ASSERT_TRUE(back.hit);
  EXPECT_NEAR(back.range_m, 0.205, 1e-9);
  EXPECT_TRUE(w.disc_free(0.5, 0.5, 0.199));
  EXPECT_FALSE(w.disc_free(0.5, 0.5, 0.201));
}

TEST(World, DiscFreeFastPathAgreesWithBruteForce) {
  // Random discs in a cluttered map: the distance-transform shortcut never changes the answer.
  std::vector<int16_t> cells(120 * 90, 0);
  hm::sim::Rng rng(99);
  for (int k = 0; k < 40; ++k) {
    const int x0 = static_cast<int>(rng.uniform(0, 115)), y0 = static_cast<int>(rng.uniform(0, 85));
    const int bw = 1 + static_cast<int>(rng.uniform(0, 5)),
              bh = 1 + static_cast<int>(rng.uniform(0, 5));
    for (int y = y0; y < std::min(90, y0 + bh); ++y)
      for (int x = x0; x < std::min(120, x0 + bw); ++x)
        cells[static_cast<size_t>(y * 120 + x)] = 100;
  }
  const World w(120, 90, 0.01, Pose2{}, cells);
  int free_count = 0;
  for (int i = 0; i < 20000; ++i) {
    const double x = rng.uniform(-0.05, 1.25), y = rng.uniform(-0.05, 0.95);
    const double r = rng.uniform(0.001, 0.2);
    bool brute = true;  // disc against every solid square near it, the outside counted solid
    const int ix0 = static_cast<int>(std::floor((x - r) / 0.01)) - 1;
    const int iy0 = static_cast<int>(std::floor((y - r) / 0.01)) - 1;
    for (int iy = iy0; iy < iy0 + 44 && brute; ++iy)
      for (int ix = ix0; ix < ix0 + 44 && brute; ++ix) {
        const bool solid = ix < 0 || iy < 0 || ix >= 120 || iy >= 90 ||
                           cells[static_cast<size_t>(iy * 120 + ix)] == 100;
        if (!solid) continue;
        const double qx = std::clamp(x, ix * 0.01, (ix + 1) * 0.01);
        const double qy = std::clamp(y, iy * 0.01, (iy + 1) * 0.01);
        if (std::hypot(qx - x, qy - y) < r - 1e-9) brute = false;
      }
    ASSERT_EQ(w.disc_free(x, y, r), brute) << x << " " << y << " r " << r;
    free_count += brute;
  }
  EXPECT_GT(free_count, 1000);
}
