#!/usr/bin/env bash
# Runs a Cortex-M3 semihosting image on qemu's lm3s6965evb machine and exits with its status.
#   tools/qemu-run.sh IMAGE.elf [TIMEOUT_S=20]
# The image prints through semihosting (SYS_WRITE, native stdout) and ends with SYS_EXIT, which
# makes qemu exit (0 for a normal exit, 1 for abort()). Exit 124: the image did not stop in time.
# qemu's "Timer with period zero, disabling" notice (lm3s6965 timers left unconfigured) is dropped.
set -uo pipefail
elf=${1:?usage: qemu-run.sh IMAGE.elf [TIMEOUT_S]}
limit=${2:-20}
command -v qemu-system-arm >/dev/null || { echo "qemu-run: qemu-system-arm not installed (tools/install-deps.sh)" >&2; exit 2; }
[ -f "$elf" ] || { echo "qemu-run: no image $elf" >&2; exit 2; }
timeout "$limit" qemu-system-arm -M lm3s6965evb -nographic -monitor none -serial null \
  -semihosting-config enable=on,target=native -kernel "$elf" \
  2> >(grep -v 'Timer with period zero' >&2)
