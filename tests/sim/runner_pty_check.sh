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

# The same over a faulty line (1e-2 of the bytes dropped, flipped, duplicated or inserted, both
# ways): the real bridge must link, keep decoding (CRC errors and resyncs counted, valid frames
# still arriving) and exit cleanly. It gets twice the clean line's time: under ASan on a loaded
# 2-core machine the handshake through 1e-2 faults once took longer than 4 s (not linked).
"$sim" --world "$src/host_sim/worlds/lab_arena.yaml" --pty --pty-link "$link" --max-sim-s 12 \
  --link-faults 1e-2 --progress-s 0 --out "$tmp/simf" >"$tmp/simf.out" 2>"$tmp/simf.err" &
sim_pid=$!
for _ in $(seq 50); do [ -L "$link" ] && break; sleep 0.1; done
"$bridge" --port "$link" --max-s 8 --out "$tmp/bridgef" --explore none >"$tmp/bridgef.out" 2>"$tmp/bridgef.err"
brc=$?
wait "$sim_pid"; src_rc=$?
[ "$brc" = 0 ] || { echo "FAIL: faulty line: bridge exit $brc"; fail=1; }
[ "$src_rc" = 0 ] || { echo "FAIL: faulty line: sim exit $src_rc"; fail=1; }
python3 - "$tmp/bridgef/report.json" "$tmp/simf/report.json" <<'PY' || fail=1
import json, sys
b = json.load(open(sys.argv[1])); s = json.load(open(sys.argv[2]))
l = b["link"]; f = s["link_faults"]
ok = True
def check(cond, what):
    global ok
    if not cond:
        print("FAIL: faulty line: " + what); ok = False
check(b["linked"], "bridge not linked")
check(f["to_bridge"]["faults"] > 0, "no faults injected")
check(l["crc_errors"] + l["framing_errors"] > 0, "the bridge saw no damaged frame")
check(l["telemetry"] > 10, "telemetry stopped arriving (%d)" % l["telemetry"])
print("faulty pty line: %d faults injected, bridge %d frames ok, %d crc errors, %d resyncs" %
      (f["to_bridge"]["faults"], l["frames_ok"], l["crc_errors"], l["resyncs"]))
sys.exit(0 if ok else 1)
PY
if [ "$fail" != 0 ]; then echo "--- sim"; cat "$tmp/simf.err"; echo "--- bridge"; cat "$tmp/bridgef.err"; fi
exit $fail
