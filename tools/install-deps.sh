#!/usr/bin/env bash
# Installs every system dependency of HandyMap from Debian 12 packages.
# Idempotent: packages already present are skipped; safe to rerun. Needs root (or sudo).
set -euo pipefail

PKGS=(
  # host build
  build-essential cmake ninja-build pkg-config git python3
  # required libraries
  libeigen3-dev libserialport-dev libgtest-dev googletest
  # pose-graph optimisation for loop closure (bridge/mapping/pose_graph)
  libceres-dev
  # AVR toolchain and emulator
  gcc-avr binutils-avr avr-libc simavr libsimavr-dev libelf-dev
  # flashing a board (the avr presets' flash target, tools/flash.sh)
  avrdude
  # Cortex-M determinism target
  gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
  # host libraries
  libcli11-dev libpng-dev nlohmann-json3-dev libyaml-cpp-dev
  # formatting check (tools/format.sh --check, run by tools/test.sh)
  clang-format
  # fuzzing / sanitizers
  clang libclang-rt-14-dev
  # live view: HTTP server library; headless browser for its end-to-end test (Node.js/npm come
  # with the machine: tests/live/run_browser_test.sh installs playwright-core from its lock file)
  libcpp-httplib-dev chromium fonts-liberation
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PKGS[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
