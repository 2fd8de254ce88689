// host_sim binding of the firmware's assert hook: print the id and abort, so a failing check is
// loud in tests and under the sanitizers.
#include "hm/core/assert.hpp"

#include <cstdio>
#include <cstdlib>

namespace hm {

[[noreturn]] void assert_failed(uint16_t id) {
  std::fprintf(stderr, "HM_ASSERT failed: id %u\n", static_cast<unsigned>(id));
  std::abort();
}

}  // namespace hm
