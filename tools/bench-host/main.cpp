// bench-host: mean wall time of one EKF step (odometry predict + gyro update + heading update),
// the production filter next to its dense fixed-size and dynamic-size Eigen baselines measured in
// the same run.
//   bench-host [--iterations N] [--repeats R] [--json FILE]
// Each figure is the best (lowest) mean over R repeats of N steps, which discards runs disturbed
// by other processes. Prints a table; --json writes ekf_step_ns, ekf_step_ns_dense_baseline,
// ekf_step_ns_dynamic_baseline, ekf_dense_over_fixed, ekf_dynamic_over_fixed. Exit status 0, 2 on a
// usage error or when FILE cannot be written.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "hm/bridge/fusion/bench.hpp"

namespace {

int usage(const char* argv0) {
  std::fprintf(stderr, "usage: %s [--iterations N] [--repeats R] [--json FILE]\n", argv0);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int iterations = 200000;
  int repeats = 5;
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (std::strcmp(argv[i], "--iterations") == 0 && has_value) {
      iterations = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--repeats") == 0 && has_value) {
      repeats = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--json") == 0 && has_value) {
      json_path = argv[++i];
    } else {
      return usage(argv[0]);
    }
  }
  if (iterations < 1 || repeats < 1) return usage(argv[0]);

  double fixed_ns = 1e300, dense_ns = 1e300, dynamic_ns = 1e300;
  for (int r = 0; r < repeats; ++r) {  // interleaved, so all see the same machine load
    fixed_ns = std::min(fixed_ns, hm::fusion::ekf_step_ns(iterations));
    dense_ns = std::min(dense_ns, hm::fusion::ekf_step_ns_dense_baseline(iterations));
    dynamic_ns = std::min(dynamic_ns, hm::fusion::ekf_step_ns_dynamic_baseline(iterations));
  }
  const double dense_ratio = dense_ns / fixed_ns;
  const double ratio = dynamic_ns / fixed_ns;
  std::printf("EKF step (predict + gyro + heading), best of %d x %d steps\n", repeats, iterations);
  std::printf("  fixed-size, structured   %10.1f ns\n", fixed_ns);
  std::printf("  fixed-size, dense        %10.1f ns   (%.2fx)\n", dense_ns, dense_ratio);
  std::printf("  dynamic-size, dense      %10.1f ns   (%.2fx)\n", dynamic_ns, ratio);
  if (!json_path.empty()) {
    std::FILE* f = std::fopen(json_path.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "bench-host: cannot write %s\n", json_path.c_str());
      return 2;
    }
    std::fprintf(f,
                 "{\n  \"ekf_step_ns\": %.3f,\n  \"ekf_step_ns_dense_baseline\": %.3f,\n"
                 "  \"ekf_step_ns_dynamic_baseline\": %.3f,\n  \"ekf_dense_over_fixed\": %.4f,\n"
                 "  \"ekf_dynamic_over_fixed\": %.4f,\n  \"ekf_iterations\": %d,\n"
                 "  \"ekf_repeats\": %d\n}\n",
                 fixed_ns, dense_ns, dynamic_ns, dense_ratio, ratio, iterations, repeats);
    std::fclose(f);
  }
  return 0;
}
