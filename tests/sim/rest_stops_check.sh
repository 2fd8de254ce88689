#!/usr/bin/env bash
# Rest stops (issue 13): the thesis robot (gyro bias random walk and noise) explores the maze for
# 600 s (seed 4) with the bridge's rest stops off and on. With them the robot stands still for a rest
# whenever the heading error its bias uncertainty has built up passes the budget: it must stop
# at least once, the heading error at the estimates' stamps must be under half its value without
# the stops (rms) and under 3 deg (max), and the trajectory error must fall as well.
# Usage: rest_stops_check.sh SIM SOURCE_DIR TMP [SIM_S]
set -u
sim=$1; src=$2; tmp=$3; secs=${4:-600}
rm -rf "$tmp"; mkdir -p "$tmp"
for rs in off on; do
  "$sim" --world "$src/host_sim/worlds/maze.yaml" --robot thesis --seed 4 --max-sim-s "$secs" \
    --rest-stops "$rs" --progress-s 0 --out "$tmp/$rs" >"$tmp/$rs.out" 2>"$tmp/$rs.err" ||
    { echo "FAIL: run with --rest-stops $rs"; cat "$tmp/$rs.err"; exit 1; }
done
python3 - "$tmp/off/report.json" "$tmp/on/report.json" <<'PY'
import json, sys
off, on = (json.load(open(f)) for f in sys.argv[1:3])
for name, r in (("rest stops off", off), ("rest stops on", on)):
    print("%s: %d stops, %d rest intervals, heading at stamp rms %.2f max %.2f deg, "
          "trajectory rms %.3f m, end error %.3f m, coverage %.3f"
          % (name, r["link"]["rest_holds"], r["link"]["rest_intervals"],
             r["heading_at_stamp_rms_deg"], r["heading_at_stamp_max_deg"],
             r["ate_at_stamp_rms_m"], r["estimate_error_m"], r["coverage"]))
fail = []
if off["link"]["rest_holds"] != 0: fail.append("stops made with --rest-stops off")
if on["link"]["rest_holds"] < 1: fail.append("no rest stop made")
if not on["heading_at_stamp_rms_deg"] < 0.5 * off["heading_at_stamp_rms_deg"]:
    fail.append("heading rms not halved by the stops")
if not on["heading_at_stamp_max_deg"] < 3.0: fail.append("heading max 3 deg or more")
if not on["ate_at_stamp_rms_m"] < off["ate_at_stamp_rms_m"]: fail.append("trajectory error not lower")
for f in fail: print("FAIL: " + f)
sys.exit(1 if fail else 0)
PY
