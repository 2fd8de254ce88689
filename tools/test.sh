#!/usr/bin/env bash
# The whole HandyMap test suite (README command 2; .ci/run calls exactly this).
#  1. installs the Debian packages it needs (tools/install-deps.sh, idempotent);
#  2. checks the C/C++ formatting against .clang-format (tools/format.sh --check);
#  3. builds both AVR firmware presets (each build prints flash/RAM and fails over the RAM budget,
#     on heap symbols or on soft-float);
#  4. builds and runs the host suite optimised (host-release preset: -O2 with line tables, so the
#     whole-system simulations and the quality gate run at speed; GoogleTest via CTest; includes
#     the no-std header/core build, the simavr and qemu cross-target tests, which use the AVR
#     builds from step 3);
#  5. builds and runs the unit suites again under ASan + UBSan (host-asan preset, -O1; see
#     ASAN_TARGETS below).
set -euo pipefail
cd "$(dirname "$0")/.."
export CTEST_OUTPUT_ON_FAILURE=1

step() { printf '\n== %s\n' "$*"; }

step "dependencies"
bash tools/install-deps.sh

step "formatting (clang-format --dry-run -Werror)"
bash tools/format.sh --check

for preset in avr-mega2560 avr-uno; do
  step "firmware build: $preset"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset"
done

step "host build + tests (optimised)"
cmake --preset host-release >/dev/null
cmake --build --preset host-release
ctest --preset host-release

# The sanitizer pass covers the code that parses or indexes untrusted bytes and fixed buffers:
# firmware core and app, protocol, link, bridge, fusion, bad inputs. (The libFuzzer targets are
# built with sanitizers in the host pass already; the whole-system simulations, the browser and
# the emulators add minutes under ASan and no new code: handymap-avrsim's bad-input case is
# PENDING in this pass, it runs in the host pass.)
ASAN_TARGETS=(hm_core_tests hm_shared_tests hm_grid_tests hm_motion_tests hm_firmware_tests
              hm_firmware_reduced_tests hm_link_firmware_tests hm_bridge_tests hm_fusion_tests
              hm_check_tests
              hm_badinput_tests hm_sim_tests handymap-sim handymap-sim-uno handymap-bridge)
step "host build + tests under ASan/UBSan (${ASAN_TARGETS[*]})"
cmake --preset host-asan >/dev/null
cmake --build --preset host-asan --target "${ASAN_TARGETS[@]}"
ctest --preset host-asan -L '^(core|shared|grid|motion|firmware|bridge|fusion|badinput|sim)$' \
  -LE 'no-asan|fuzz|simavr|browser|avrsim|target|soak|live'
