// The committed worlds in host_sim/worlds/ are exactly what tools/gen-worlds.py produces, and they
// load with the advertised sizes and start poses.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "hm/sim/world.hpp"

namespace fs = std::filesystem;

namespace {
const std::string kSrc = HM_SOURCE_DIR;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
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
  EXPECT_EQ(files, 6);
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
