#!/usr/bin/env bash
# --pty mode with the real bridge: handymap-sim exposes the firmware UART as a pseudo-terminal
# (symlinked), handymap-bridge opens it with its serial transport and must accept the firmware's
# Hello. Usage: runner_pty_check.sh SIM BRIDGE SOURCE_DIR TMP
set -u
sim=$1; bridge=$2; src=$3; tmp=$4
rm -rf "$tmp"; mkdir -p "$tmp"
link="$tmp/tty-hm"
"$sim" --world "$src/host_sim/worlds/lab_arena.yaml" --pty --pty-link "$link" --max-sim-s 8 \
  --progress-s 0 --out "$tmp/sim" >"$tmp/sim.out" 2>"$tmp/sim.err" &
sim_pid=$!
for _ in $(seq 50); do [ -L "$link" ] && break; sleep 0.1; done
if [ ! -L "$link" ]; then echo "FAIL: no pty link"; cat "$tmp/sim.err"; kill "$sim_pid"; exit 1; fi
"$bridge" --port "$link" --max-s 4 --out "$tmp/bridge" --explore none >"$tmp/bridge.out" 2>"$tmp/bridge.err"
brc=$?
wait "$sim_pid"; src_rc=$?
fail=0
[ "$brc" = 0 ] || { echo "FAIL: bridge exit $brc"; fail=1; }
[ "$src_rc" = 0 ] || { echo "FAIL: sim exit $src_rc"; fail=1; }
grep -q "firmware: board 'mega2560'" "$tmp/bridge.err" || { echo "FAIL: the bridge saw no valid Hello"; fail=1; }
grep -q '"linked": true' "$tmp/bridge/report.json" 2>/dev/null || { echo "FAIL: bridge report not linked"; fail=1; }
grep -q '"telemetry": [1-9]' "$tmp/bridge/report.json" 2>/dev/null || { echo "FAIL: no telemetry reached the bridge"; fail=1; }
[ -L "$link" ] && { echo "FAIL: pty link left behind"; fail=1; }
if [ "$fail" != 0 ]; then echo "--- sim"; cat "$tmp/sim.err"; echo "--- bridge"; cat "$tmp/bridge.err"; fi
exit $fail
