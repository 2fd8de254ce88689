// Host binding of the trace replay (tests/target/README.md): results go to stdout.
#include <cstdio>

#include "trace_replay.hpp"

void hm_target_write(const char* text, size_t n) {
  std::fwrite(text, 1, n, stdout);
}

int main() {
  return hm_trace_replay_main();
}
