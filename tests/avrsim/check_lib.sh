# Sourced by check.sh and check_uno.sh: run_board NAME ELF FAULTS runs an emulated board
# ($avrsim, in $world) on a pty in the background and handymap-bridge --check ($bridge) on it,
# leaving $out/NAME/check.txt, check.err, sim.log and rc; expect NAME PATTERN WHAT greps
# check.txt; expect_rc NAME CODE. Both set fail=1 on a miss; report_on_failure NAME... prints the
# logs when fail is set.
fail=0
run_board() {
  local d="$out/$1"; mkdir -p "$d"
  "$avrsim" --world "$world" --elf "$2" --pty --pty-link "$d/tty" --max-sim-s 60 --progress-s 0 \
    --out "$d/sim" ${3:+--wiring-faults "$3"} >"$d/sim.log" 2>&1 &
  local pid=$!
  for _ in $(seq 100); do [ -L "$d/tty" ] && break; sleep 0.1; done
  "$bridge" --check --port "$d/tty" >"$d/check.txt" 2>"$d/check.err"
  echo $? >"$d/rc"
  kill "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
}
expect() {
  if grep -qE -- "$2" "$out/$1/check.txt"; then echo "  ok    $1: $3"; else echo "  FAIL  $1: $3"; fail=1; fi
}
expect_rc() {
  local rc; rc=$(cat "$out/$1/rc")
  if [ "$rc" = "$2" ]; then echo "  ok    $1: exit $2"; else echo "  FAIL  $1: exit $rc (want $2)"; fail=1; fi
}
report_on_failure() {
  [ "$fail" = 0 ] && return
  for n in "$@"; do echo "--- $n"; cat "$out/$n/check.txt" "$out/$n/check.err"; tail -3 "$out/$n/sim.log"; done
}
