#!/usr/bin/env bash
# replay_log.gopigo3: the GoPiGo3 "Carl" run (encoders, BNO055 heading, a ToF ranger on a pan
# servo: a swept sensor like the HandyBoard's servo sonar) imported as wheel odometry plus the
# heading's rate as the gyro, fused by the bridge's EKF and mapped through --replay-log. There is no ground truth: the figures are the run's own (3010 rows,
# the wheel travel of PROVENANCE.md, a path that returns near its start) and the walls' coherence,
# which the pan angle's sign decides (the wrong sign scatters the walls; it is checked to).
# Usage: gopigo3_check.sh BRIDGE SOURCE_DIR SHARED_DIR TMP_DIR
set -u
. "$(dirname "$0")/common.sh" "$@" gopigo3-carl-tof-imu-odom gpg3_config.json

python3 "$src/tools/import-log" gopigo3 "$data" "$tmp/gopigo3.csv"
check "import-log gopigo3" $?
python3 "$src/tools/import-log" gopigo3 "$data" "$tmp/flipped.csv" --pan-sign 1
check "import-log gopigo3 --pan-sign 1" $?
"$bridge" --replay-log "$tmp/gopigo3.csv" --out "$tmp/map"
check "handymap-bridge --replay-log" $?
"$bridge" --replay-log "$tmp/flipped.csv" --out "$tmp/flipped"
check "handymap-bridge --replay-log (pan flipped)" $?
python3 - "$tmp/gopigo3.csv" "$tmp/map" "$tmp/flipped" <<'PY' || fail=1
import json, math, re, sys
ok = True
def check(cond, what):
    global ok
    print(("ok: " if cond else "FAIL: ") + what)
    ok = ok and cond
def walls(d):
    """Fraction of occupied cells with >= 2 occupied 8-neighbours, and with none."""
    b = open(d + "/map.pgm", "rb").read()
    m = re.match(rb"P5\s+(?:#.*\s+)*(\d+)\s+(\d+)\s+(\d+)\s", b)
    w, h = int(m.group(1)), int(m.group(2))
    px = b[m.end():m.end() + w * h]
    occ = {(x, y) for y in range(h) for x in range(w) if px[y * w + x] == 0}
    n = [sum((x + a, y + c) in occ for a in (-1, 0, 1) for c in (-1, 0, 1) if a or c) for x, y in occ]
    return len(occ), sum(k >= 2 for k in n) / max(1, len(occ)), sum(k == 0 for k in n) / max(1, len(occ))
rows = [l for l in open(sys.argv[1]) if l[:1].isdigit()]
last = rows[-1].split(",")
r = json.load(open(sys.argv[2] + "/report.json"))
check(r["rows"] == 3010, "3010 rows (%d)" % r["rows"])
check(1500 < r["echoes"] < r["readings"], "ranges of 3000 mm read as no target (%d echoes of %d)" % (r["echoes"], r["readings"]))
# PROVENANCE: l_enc reaches 13127 deg of wheel rotation, about 7.4 m of travel; the pose path also
# counts the backward moves.
check(7.0 < r["path_m"] < 11.0, "path %.2f m" % r["path_m"])
# The log holds the wheels' dead reckoning and the IMU heading's rate; the bridge fuses them.
wheels = math.hypot(float(last[1]), float(last[2]))
check(r["pose_source"].startswith("wheel odometry and gyro, fused"), "pose source: " + r["pose_source"])
check(r["fusion"]["gyro_samples"] == 3009, "every row's gyro fused (%d)" % r["fusion"]["gyro_samples"])
check(abs(r["fusion"]["wheels_only_end_from_start_m"] - wheels) < 1e-6, "the report's wheels-only end is the log's")
check(r["end_from_start_m"] < 0.15, "the fused path ends %.3f m from its start (the run returns near it)" % r["end_from_start_m"])
check(r["end_from_start_m"] < wheels, "nearer than the wheels alone (%.3f m): the gyro carries the heading" % wheels)
n, joined, lone = walls(sys.argv[2])
fn, fjoined, flone = walls(sys.argv[3])
print("occupied cells %d: %.2f with two or more occupied neighbours, %.2f with none; pan flipped: %d, %.2f, %.2f" % (n, joined, lone, fn, fjoined, flone))
check(n >= 150, "walls mapped (%d occupied cells)" % n)
check(joined >= 0.75 and lone <= 0.10, "walls are lines, not scatter (%.2f joined, %.2f lone)" % (joined, lone))
check(joined > fjoined + 0.1, "the pan sign matters and the importer's is the coherent one")
sys.exit(0 if ok else 1)
PY
# A swept sensor's pan column missing: refused with the line, nothing written.
sed 's/^t_s,x_m,y_m,theta_rad,r0_m,pan0_deg,gyro_z_rad_s,enc_l,enc_r$/t_s,x_m,y_m,theta_rad,r0_m,gyro_z_rad_s,enc_l,enc_r/' \
  "$tmp/gopigo3.csv" >"$tmp/no_pan.csv"
"$bridge" --replay-log "$tmp/no_pan.csv" --out "$tmp/bad" 2>"$tmp/bad.err"
rc=$?
[ "$rc" = 2 ] && grep -q "no_pan.csv:5: column line must be .* one pan<i>_deg per swept sonar (1)" "$tmp/bad.err" && [ ! -e "$tmp/bad" ]
st=$?
check "a swept sonar without its pan column: exit $rc, $(cat "$tmp/bad.err")" $st
# A gyro value that is no number: refused with its line.
awk -F, 'BEGIN{OFS=","} NR==9{$7="fast"} {print}' "$tmp/gopigo3.csv" >"$tmp/bad_gyro.csv"
"$bridge" --replay-log "$tmp/bad_gyro.csv" --out "$tmp/bad2" 2>"$tmp/bad2.err"
rc=$?
[ "$rc" = 2 ] && grep -q "bad_gyro.csv:9: gyro_z_rad_s ('fast') is not a number" "$tmp/bad2.err" && [ ! -e "$tmp/bad2" ]
st=$?
check "a gyro rate that is no number: exit $rc, $(cat "$tmp/bad2.err")" $st
exit $fail
