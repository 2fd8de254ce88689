#!/usr/bin/env bash
# The whole HandyMap test suite (README command 2; .ci/run calls exactly this).
#  1. installs the Debian packages it needs (tools/install-deps.sh, idempotent);
#  2. builds both AVR firmware presets (each build prints flash/RAM and fails over the RAM budget,
#     on heap symbols or on soft-float);
#  3. builds and runs the host suite (GoogleTest via CTest; includes the no-std header/core build,
#     the simavr and qemu cross-target tests, which use the AVR builds from step 2);
#  4. builds and runs the suite again under ASan + UBSan.
set -euo pipefail
cd "$(dirname "$0")/.."
export CTEST_OUTPUT_ON_FAILURE=1

step() { printf '\n== %s\n' "$*"; }

step "dependencies"
bash tools/install-deps.sh

for preset in avr-mega2560 avr-uno; do
  step "firmware build: $preset"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset"
done

step "host build + tests"
cmake --preset host >/dev/null
cmake --build --preset host
ctest --preset host

step "host build + tests under ASan/UBSan"
cmake --preset host-asan >/dev/null
cmake --build --preset host-asan
ctest --preset host-asan -LE 'no-asan'
