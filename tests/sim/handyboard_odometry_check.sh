#!/usr/bin/env bash
# The Uno firmware's single-channel odometry stays on the truth (issue 16): the noise-free
# HandyBoard robot (handyboard_ideal: every error and noise term 0) explores the lab arena on the
# reduced firmware; its odometry must end within 0.15 m of the truth, with the heading within 8 deg
# at every estimate along the run, and the exploration must finish with coverage >= 0.90 (host_sim
# drives the firmware's compile-time geometry: 65 mm wheels, 200 mm base, 1440 edges per turn).
# Before the encoder tracker modelled the motors' lag (EncoderTracker, motor_tau_ms) the edges of
# every reversed wheel were counted backwards while it coasted: 3.1 m and up to 176 deg off,
# coverage 0.886.
# Usage: handyboard_odometry_check.sh SIM_UNO SOURCE_DIR TMP
set -u
sim=$1; src=$2; tmp=$3
rm -rf "$tmp"; mkdir -p "$tmp"
"$sim" --world "$src/host_sim/worlds/lab_arena.yaml" --robot handyboard_ideal --seed 1 \
  --max-sim-s 900 --progress-s 0 --out "$tmp/run" >"$tmp/run.out" 2>"$tmp/run.err" ||
  { echo "FAIL: the run"; cat "$tmp/run.err"; exit 1; }
python3 - "$tmp/run/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
missing = [k for k in ("odometry_error_at_stamp_m", "heading_at_stamp_max_deg", "coverage",
                       "exploration_done", "firmware") if k not in r]
if missing:
    print("FAIL: report.json lacks " + ", ".join(missing)); sys.exit(1)
# The bridge fuses no gyro on this robot, so its estimate is the firmware's odometry, and the
# heading at the estimates' stamps is the odometry's.
odo, head = r["odometry_error_at_stamp_m"], r["heading_at_stamp_max_deg"]
print("handyboard_ideal on the uno firmware: odometry %.3f m off at the end, heading at most %.1f deg "
      "off, coverage %.3f, done %s at %.0f s, %d collisions"
      % (odo, head, r["coverage"], r["exploration_done"], r["sim_time_s"], r["collisions"]))
fail = []
if r["firmware"]["board"] != "uno": fail.append("not the uno firmware")
if odo > 0.15: fail.append("odometry error above 0.15 m")
if head > 8.0: fail.append("heading error above 8 deg")
if not r["exploration_done"] or r["coverage"] < 0.90: fail.append("exploration not done with coverage >= 0.90")
for f in fail: print("FAIL: " + f)
sys.exit(1 if fail else 0)
PY
