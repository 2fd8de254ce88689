// libFuzzer target for the robot config parser (issue 8): the input is written to a temporary
// robot.yaml and given to load_robot_config. It must return a RobotConfig or throw
// hm::sim::SimError; any other exception, a crash or a sanitizer report is a bug. A returned
// config must satisfy the documented invariants (a name, at least one sonar, min < max range).
//
// Build and run: tests/fuzz/tests.cmake (CTest `fuzz_robot`), or by hand:
//   clang++ -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -Ihost_sim/world/include \
//     -DHM_SIM_ROBOTS_DIR='"host_sim/robots"' tests/fuzz/fuzz_robot.cpp host_sim/world/*.cpp \
//     -lyaml-cpp -lpng -o fuzz_robot
//   ./fuzz_robot -max_total_time=15 tests/fuzz/corpus/robot
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "hm/sim/robot_config.hpp"
#include "hm/sim/sim_error.hpp"

namespace {

void check(bool ok) {
  if (!ok) __builtin_trap();
}

const std::string& robot_path();

void remove_temp_dir() {
  const std::string& p = robot_path();
  unlink(p.c_str());
  rmdir(p.substr(0, p.rfind('/')).c_str());
}

const std::string& robot_path() {
  static const std::string path = [] {
    char tmpl[] = "/tmp/hm_fuzz_robot_XXXXXX";
    check(mkdtemp(tmpl) != nullptr);
    return std::string(tmpl) + "/robot.yaml";
  }();
  static const int registered = std::atexit(remove_temp_dir);
  (void)registered;
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = robot_path();
  FILE* f = std::fopen(path.c_str(), "wb");
  check(f != nullptr);
  check(size == 0 || std::fwrite(data, 1, size, f) == size);
  std::fclose(f);
  try {
    const hm::sim::RobotConfig rc = hm::sim::load_robot_config(path);
    check(!rc.name.empty() && !rc.sonars.empty());
    check(rc.sonar.max_range_m > rc.sonar.min_range_m);
    check(rc.drive.wheel_diameter_m > 0.0 && rc.drive.base_width_m > 0.0);
  } catch (const hm::sim::SimError& e) {
    check(!e.problem().empty());
  }
  return 0;
}
