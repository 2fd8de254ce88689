#!/usr/bin/env bash
# The board's HIMM window as the PC gets it (issue 16): handymap-sim-uno (handyboard robot, 16 x 16
# window) and handymap-sim (thesis robot, 80 x 80) explore the lab arena for 120 simulated s; each
# run's window.pgm must be the firmware's window size, window.png must exist, and the bridge's
# mirror (GridDeltas alone) must sit within 2 cells of the firmware's origin and agree with the
# firmware's RAM on at least 90 % of the cells. The run stops while the robot moves: the changes
# since the last GridDelta, and a scroll not yet reported, are still on their way (measured at
# 120 s: Uno 232 of 256 equal, one column behind; Mega 6255 of 6400). Reading a delta's value as
# the code instead of the count gave 68 of 256 and 3498 of 6400.
# Usage: window_dump_check.sh SIM_UNO SIM SOURCE_DIR TMP
set -u
sim_uno=$1; sim=$2; src=$3; tmp=$4
rm -rf "$tmp"; mkdir -p "$tmp"
fail=0
for pair in "$sim_uno:handyboard" "$sim:thesis"; do
  bin=${pair%%:*}; robot=${pair##*:}
  out="$tmp/$robot"
  "$bin" --world "$src/host_sim/worlds/lab_arena.yaml" --robot "$robot" --seed 1 \
    --max-sim-s 120 --progress-s 0 --out "$out" >"$out.out" 2>"$out.err" ||
    { echo "FAIL: $robot run"; cat "$out.err"; fail=1; continue; }
  python3 - "$out" "$robot" <<'PY' || fail=1
import json, os, sys
d, robot = sys.argv[1], sys.argv[2]
r = json.load(open(d + "/report.json"))
fw, win, chk = r["firmware"], r.get("window", {}), r.get("window_check")
errors = []
if not win.get("received"):
    errors.append("no window received")
if chk is None:
    errors.append("no window_check in report.json")
with open(d + "/window.pgm", "rb") as f:
    head = f.read(20).split(b"\n")
if head[0] != b"P5" or head[1] != b"%d %d" % (fw["grid_w_cells"], fw["grid_h_cells"]):
    errors.append("window.pgm is %r, the firmware's window %dx%d" % (head[:2], fw["grid_w_cells"], fw["grid_h_cells"]))
if not os.path.getsize(d + "/window.png") > 0:
    errors.append("window.png empty")
if chk is not None:
    print("%s on %s: window %dx%d at (%d, %d), %d observed cells; %d of %d equal to the firmware's RAM"
          % (robot, fw["board"], win["w_cells"], win["h_cells"], win["origin_x_cells"], win["origin_y_cells"],
             win["observed_cells"], chk["equal_cells"], chk["cells"]))
    if (abs(chk["board_origin_x_cells"] - win["origin_x_cells"]) > 2 or
            abs(chk["board_origin_y_cells"] - win["origin_y_cells"]) > 2):
        errors.append("origin more than 2 cells from the firmware's (%d, %d)" % (chk["board_origin_x_cells"], chk["board_origin_y_cells"]))
    if chk["equal_fraction"] < 0.90:
        errors.append("only %.3f of the cells equal the firmware's" % chk["equal_fraction"])
    if win["observed_cells"] < 0.1 * chk["cells"]:
        errors.append("only %d cells observed" % win["observed_cells"])
for e in errors:
    print("FAIL: %s: %s" % (robot, e))
sys.exit(1 if errors else 0)
PY
done
exit $fail
