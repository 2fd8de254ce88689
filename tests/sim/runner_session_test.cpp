// handymap-sim sessions: determinism by seed (byte-identical files), replay of sensors.csv to the
// same map bytes, the square demo's no-slip tolerance and the landmark demo's corrections.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>

#include "hm/sim/robot_config.hpp"
#include "hm/sim/session.hpp"

namespace {

using namespace hm::sim;

const std::string kSrc = HM_SOURCE_DIR;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string out_dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "hm_runner_" + name;
  std::filesystem::remove_all(d);
  return d;
}

int run(SimSettings s) {
  s.print_report = false;
  s.progress_s = 0.0;
  std::FILE* sink = std::fopen("/dev/null", "w");
  const int rc = run_sim_main(s, sink, sink);
  std::fclose(sink);
  return rc;
}

SimSettings short_run(const std::string& out, uint64_t seed) {
  SimSettings s;
  s.world_path = kSrc + "/host_sim/worlds/lab_arena.yaml";
  s.seed = seed;
  s.max_sim_s = 12.0;
  s.out_dir = out;
  return s;
}

TEST(RunnerSession, SameSeedSameBytesOtherSeedOtherBytes) {
  const std::string a = out_dir("det_a"), b = out_dir("det_b"), c = out_dir("det_c");
  ASSERT_EQ(run(short_run(a, 5)), kExitOk);
  ASSERT_EQ(run(short_run(b, 5)), kExitOk);
  ASSERT_EQ(run(short_run(c, 6)), kExitOk);
  for (const char* f :
       {"map.pgm", "map.yaml", "map.png", "counts.pgm", "trajectory.csv", "sensors.csv"}) {
    const std::string x = slurp(a + "/" + f);
    EXPECT_FALSE(x.empty()) << f;
    EXPECT_EQ(x, slurp(b + "/" + f)) << f << " differs between two runs with seed 5";
  }
  EXPECT_NE(slurp(a + "/sensors.csv"), slurp(c + "/sensors.csv"));
  const std::string report = slurp(a + "/report.json");
  for (const char* key :
       {"\"sim_time_s\"", "\"wall_time_s\"", "\"speedup\"", "\"distance_m\"", "\"collisions\"",
        "\"exploration_done\"", "\"coverage\"", "\"accuracy\"", "\"occupied_recall\"",
        "\"occupied_precision\"", "\"walls_as_free\"", "\"observable_free_m2\"", "\"link\""}) {
    EXPECT_NE(report.find(key), std::string::npos) << key;
  }
}

TEST(RunnerSession, ReplayReproducesTheMapBytes) {
  const std::string a = out_dir("rep_a"), b = out_dir("rep_b");
  ASSERT_EQ(run(short_run(a, 9)), kExitOk);
  SimSettings r;
  r.replay_path = a + "/sensors.csv";
  r.out_dir = b;
  ASSERT_EQ(run(r), kExitOk);
  for (const char* f : {"map.pgm", "map.yaml", "counts.pgm"}) {
    const std::string x = slurp(a + "/" + f);
    EXPECT_FALSE(x.empty()) << f;
    EXPECT_EQ(x, slurp(b + "/" + f)) << f << " of the replay differs from the original run";
  }
  // The replay's firmware + bridge trajectory (estimate and odometry columns) is the original's.
  EXPECT_NE(slurp(b + "/report.json").find("\"mode\": \"replay\""), std::string::npos);
}

// The bridge's sonar model spreads a reading as widely as the robot's sonar scatters its ranges
// (the robot YAML's sonar.noise_frac), and says so in report.json.
TEST(RunnerSession, TheBridgeModelsTheRobotsRangeNoise) {
  for (const auto& [robot, frac] : {std::pair<const char*, const char*>{"thesis", "0.03"},
                                    std::pair<const char*, const char*>{"thesis_ideal", "0.0"}}) {
    const std::string a = out_dir(std::string("noise_") + robot);
    SimSettings s = short_run(a, 3);
    s.robot = robot;
    s.max_sim_s = 2.0;
    ASSERT_EQ(run(s), kExitOk) << robot;
    const std::string report = slurp(a + "/report.json");
    EXPECT_NE(report.find(std::string("\"range_sigma_frac\": ") + frac + ","), std::string::npos)
        << robot << ": " << report.substr(report.find("\"sonar_model\""), 120);
  }
}

TEST(RunnerSession, BadInputsGiveTheDocumentedExitCodes) {
  SimSettings s;
  s.world_path = kSrc + "/host_sim/worlds/no_such_world.yaml";
  EXPECT_EQ(run(s), kExitRuntime);
  s.world_path = kSrc + "/host_sim/worlds/lab_arena.yaml";
  s.robot = "handyboard";  // servo sonar + single-channel encoders: not this firmware build
  EXPECT_EQ(run(s), kExitUsage);
  s.robot = "no_such_preset";
  EXPECT_EQ(run(s), kExitUsage);
  SimSettings none;
  EXPECT_EQ(run(none), kExitUsage);  // no --world
}

// The square without slip or systematic error returns to the start within 50 mm and 8 degrees:
// the firmware's segment executor stops within its ramp-down (about 200 counts = 28 mm per
// segment, partly cancelling over the square) and counts are 0.14 mm each.
TEST(RunnerSquare, NoSlipReturnsWithinTolerance) {
  const SquareResult r = run_square_demo(load_robot("thesis"), 1, true);
  EXPECT_TRUE(r.completed);
  EXPECT_LT(r.error_m, 0.050) << "return-to-start error " << r.error_m * 1e3 << " mm";
  EXPECT_LT(std::abs(r.heading_error_deg), 8.0);
  EXPECT_LT(r.odometry_error_m, 0.005);  // no slip: the firmware's odometry is the truth
  EXPECT_EQ(r.collisions, 0u);
  EXPECT_GT(r.distance_m, 3.3);  // 4 x 914 mm
  std::printf("square, no slip: error %.1f mm, heading %+.1f deg (%s)\n", r.error_m * 1e3,
              r.heading_error_deg, r.method.c_str());
}

TEST(RunnerSquare, PresetErrorsAreReported) {
  const SquareResult r = run_square_demo(load_robot("thesis"), 1, false);
  EXPECT_TRUE(r.completed);
  EXPECT_GT(r.odometry_error_m, 0.01);  // slip and wheel errors: odometry and truth part
  std::printf("square, preset errors: error %.1f mm, heading %+.1f deg, odometry error %.1f mm\n",
              r.error_m * 1e3, r.heading_error_deg, r.odometry_error_m * 1e3);
}

TEST(RunnerLandmark, CrossingsCorrectThePose) {
  const LandmarkResult with = run_landmark_demo(load_robot("thesis"), 1, true);
  EXPECT_EQ(with.landmarks, 4);
  EXPECT_GE(with.fixes, 3);
  ASSERT_GE(with.fix_log.size(), 3u);
  // The first crossings (before heading drift makes matching ambiguous) shrink the pose error.
  int improved = 0;
  for (size_t i = 0; i < 3; ++i)
    improved += with.fix_log[i].error_after_m < with.fix_log[i].error_before_m;
  EXPECT_GE(improved, 2);
  const LandmarkResult without = run_landmark_demo(load_robot("thesis"), 1, false);
  EXPECT_EQ(without.fixes, 0);
}

}  // namespace
