#!/usr/bin/env bash
# Runs an ATmega2560 image in simavr (16 MHz) and prints what it wrote to USART0, one line per
# line written. The image ends by sleeping with interrupts off, which stops simavr.
#   tests/target/simavr-run.sh IMAGE.elf [TIMEOUT_S=30]
# simavr's UART model echoes each received line in colour with the newline shown as '.'; both
# are undone here. Exit 124: the image did not stop in time.
set -uo pipefail
elf=${1:?usage: simavr-run.sh IMAGE.elf [TIMEOUT_S]}
limit=${2:-30}
command -v simavr >/dev/null || { echo "simavr-run: simavr not installed (tools/install-deps.sh)" >&2; exit 2; }
[ -f "$elf" ] || { echo "simavr-run: no image $elf" >&2; exit 2; }
out=$(timeout "$limit" simavr -m atmega2560 -f 16000000 "$elf" 2>&1)
rc=$?
printf '%s\n' "$out" | sed -e 's/\x1b\[[0-9;]*m//g' -e 's/\.$//' | grep -v '^Loaded [0-9]* \.'
exit $rc
