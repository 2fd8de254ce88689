#!/usr/bin/env bash
# Cross-target determinism check: runs the trace replay on the host, on a Cortex-M3 in qemu and
# on an ATmega2560 in simavr, and fails unless all three print the same complete set of
# "HM-TRACE <stage> <hash>" lines (ending with "HM-TRACE end"). With GOLDEN_HASH_FILE
# (tests/golden/grid_trace.hash) the "HM-TRACE grid_golden 0x<hash>" line must also carry the
# committed hash of the golden grid trace.
#   tests/target/determinism.sh HOST_EXE ARM_ELF AVR_ELF [GOLDEN_HASH_FILE]
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
[ $# -eq 3 ] || [ $# -eq 4 ] || {
  echo "usage: determinism.sh HOST_EXE ARM_ELF AVR_ELF [GOLDEN_HASH_FILE]" >&2
  exit 2
}

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# run NAME COMMAND...: keeps the HM-TRACE lines of one run in $tmp/NAME.
run() {
  local name=$1
  shift
  "$@" >"$tmp/$name.raw" 2>&1
  local rc=$?
  grep -oE '^HM-TRACE [a-z0-9_]+( [0-9a-f]{16}| 0x[0-9a-f]{8}| 0x[0-9a-f]{4})?' "$tmp/$name.raw" >"$tmp/$name" || true
  if [ $rc -ne 0 ] || ! grep -qx 'HM-TRACE end' "$tmp/$name"; then
    echo "FAIL: $name run incomplete (exit status $rc); its output:"
    sed 's/^/  | /' "$tmp/$name.raw"
    return 1
  fi
  echo "$name: $(wc -l <"$tmp/$name") lines, $(grep ' total ' "$tmp/$name")"
}

ok=1
run host "$1" || ok=0
run cortex-m3 bash "$root/tools/qemu-run.sh" "$2" || ok=0
run atmega2560 bash "$here/simavr-run.sh" "$3" || ok=0
[ $ok -eq 1 ] || exit 1

for t in cortex-m3 atmega2560; do
  if ! diff -u --label host --label "$t" "$tmp/host" "$tmp/$t"; then
    echo "FAIL: $t differs from host"
    ok=0
  fi
done
[ $ok -eq 1 ] || exit 1
if [ $# -eq 4 ]; then
  want=$(tr -d '[:space:]' <"$4")
  got=$(sed -n 's/^HM-TRACE grid_golden 0x//p' "$tmp/host")
  if [ -z "$want" ] || [ "$got" != "$want" ]; then
    echo "FAIL: golden grid trace hash ${got:-missing} on all three targets, $4 has ${want:-nothing}"
    exit 1
  fi
  echo "golden grid trace: 0x$got on all three targets = $4"
fi
echo "PASS: host, cortex-m3 and atmega2560 print identical hashes"
sed 's/^/  /' "$tmp/host"
