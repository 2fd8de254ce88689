// libFuzzer target for the world loader (issue 8): map_server YAML plus its image.
//
// An input is "<yaml bytes>" kImageMarker "<image bytes>" (no marker: YAML only, no image file).
// The fuzzer writes map.yaml and map.pgm into a private temporary folder and calls load_world on
// map.yaml (the seeds say `image: map.pgm`; the image format is taken from its magic bytes, so the
// one name serves PGM, PPM, PNG and BMP). Properties checked on every input:
//  1. load_world either returns a World or throws hm::sim::SimError; any other exception, a crash,
//     a sanitizer report or an allocation above libFuzzer's -malloc_limit_mb is a bug.
//  2. A returned World is consistent: cells() has width * height entries, each value allowed by
//     the mode, and a start pose, when given, lies in a free (non-solid) cell.
//
// Build and run: tests/fuzz/tests.cmake (CTest `fuzz_world`), or by hand:
//   clang++ -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -Ihost_sim/world/include \
//     -DHM_SIM_ROBOTS_DIR='"host_sim/robots"' tests/fuzz/fuzz_world.cpp host_sim/world/*.cpp \
//     -lyaml-cpp -lpng -o fuzz_world
//   ./fuzz_world -max_total_time=15 tests/fuzz/corpus/world
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "hm/sim/sim_error.hpp"
#include "hm/sim/world.hpp"

namespace {

constexpr char kImageMarker[] = "\n#--image--\n";

void check(bool ok) {
  if (!ok) __builtin_trap();
}

const std::string& temp_dir();

void remove_temp_dir() {
  unlink((temp_dir() + "/map.yaml").c_str());
  unlink((temp_dir() + "/map.pgm").c_str());
  rmdir(temp_dir().c_str());
}

const std::string& temp_dir() {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/hm_fuzz_world_XXXXXX";
    check(mkdtemp(tmpl) != nullptr);
    return std::string(tmpl);
  }();
  static const int registered = std::atexit(remove_temp_dir);
  (void)registered;
  return dir;
}

void write_file(const std::string& path, const uint8_t* data, size_t n) {
  FILE* f = std::fopen(path.c_str(), "wb");
  check(f != nullptr);
  check(n == 0 || std::fwrite(data, 1, n, f) == n);
  std::fclose(f);
}

bool contains(const uint8_t* data, size_t n, const char* s) {
  const size_t k = std::strlen(s);
  for (size_t i = 0; i + k <= n; ++i)
    if (std::memcmp(data + i, s, k) == 0) return true;
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  size_t yaml_bytes = size;
  const size_t marker_bytes = sizeof kImageMarker - 1;
  for (size_t i = 0; i + marker_bytes <= size; ++i)
    if (std::memcmp(data + i, kImageMarker, marker_bytes) == 0) {
      yaml_bytes = i;
      break;
    }
  // An absolute image path may name a device that never ends (/dev/zero) or a huge file; that is
  // the user's choice, not a loader bug, so such inputs are skipped.
  if (contains(data, yaml_bytes, "/dev") || contains(data, yaml_bytes, "/proc") ||
      contains(data, yaml_bytes, "/sys"))
    return 0;
  const std::string dir = temp_dir();
  const std::string yaml_path = dir + "/map.yaml";
  const std::string image_path = dir + "/map.pgm";
  write_file(yaml_path, data, yaml_bytes);
  if (yaml_bytes < size) {
    const size_t at = yaml_bytes + marker_bytes;
    write_file(image_path, data + at, size - at);
  } else {
    unlink(image_path.c_str());
  }
  try {
    const hm::sim::World w = hm::sim::load_world(yaml_path);
    check(w.width_cells() > 0 && w.height_cells() > 0 && w.resolution_m() > 0.0);
    check(w.cells().size() ==
          static_cast<size_t>(w.width_cells()) * static_cast<size_t>(w.height_cells()));
    for (const int16_t v : w.cells()) {
      if (w.mode() == hm::sim::MapMode::Raw)
        check(v >= 0 && v <= 255);
      else
        check(v == hm::sim::kCellUnknown || (v >= 0 && v <= 100));
    }
    if (w.start()) {
      int ix = 0, iy = 0;
      check(w.cell_of(w.start()->x_m, w.start()->y_m, ix, iy));
      check(!w.is_solid(ix, iy));
    }
  } catch (const hm::sim::SimError& e) {
    check(e.what() != nullptr && !e.problem().empty());
  }
  return 0;
}
