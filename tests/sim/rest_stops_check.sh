#!/usr/bin/env bash
# Rest stops (issue 13): the thesis robot (gyro bias random walk and noise) explores the apartment
# for 600 s with the bridge's rest stops off and on, seeds 4-6. With them the robot stands still for
# a rest whenever the heading error its bias uncertainty has built up passes the budget. Checked
# over the three seeds, because one run's heading error depends on where its natural stops fell:
# every run with the stops makes at least one and keeps its heading error at the estimates' stamps
# under 3 deg, and the stops cut the mean heading error (rms) by a quarter and the mean trajectory
# error. Without the stops at least one run passes 3 deg, so the bound is the stops' doing.
# Usage: rest_stops_check.sh SIM SOURCE_DIR TMP [SIM_S]
set -u
sim=$1; src=$2; tmp=$3; secs=${4:-600}
rm -rf "$tmp"; mkdir -p "$tmp"
seeds="4 5 6"
for rs in off on; do
  pids=()
  for seed in $seeds; do
    "$sim" --world "$src/host_sim/worlds/apartment.yaml" --robot thesis --seed "$seed" \
      --max-sim-s "$secs" --rest-stops "$rs" --progress-s 0 --out "$tmp/$rs$seed" \
      >"$tmp/$rs$seed.out" 2>"$tmp/$rs$seed.err" &
    pids+=($!)
  done
  i=0
  for seed in $seeds; do
    wait "${pids[$i]}" || { echo "FAIL: seed $seed with --rest-stops $rs"; cat "$tmp/$rs$seed.err"; exit 1; }
    i=$((i + 1))
  done
done
python3 - "$tmp" $seeds <<'PY'
import json, sys
tmp, seeds = sys.argv[1], sys.argv[2:]
runs = {rs: [json.load(open("%s/%s%s/report.json" % (tmp, rs, s))) for s in seeds]
        for rs in ("off", "on")}
for rs, rr in runs.items():
    for s, r in zip(seeds, rr):
        print("rest stops %-3s seed %s: %2d stops, %3d rest intervals, heading at stamp rms %.2f "
              "max %.2f deg, trajectory rms %.3f m, end error %.3f m, coverage %.3f"
              % (rs, s, r["link"]["rest_holds"], r["link"]["rest_intervals"],
                 r["heading_at_stamp_rms_deg"], r["heading_at_stamp_max_deg"],
                 r["ate_at_stamp_rms_m"], r["estimate_error_m"], r["coverage"]))
mean = lambda rs, k: sum(r[k] for r in runs[rs]) / len(runs[rs])
print("mean heading rms off %.2f on %.2f deg; mean trajectory rms off %.3f on %.3f m"
      % (mean("off", "heading_at_stamp_rms_deg"), mean("on", "heading_at_stamp_rms_deg"),
         mean("off", "ate_at_stamp_rms_m"), mean("on", "ate_at_stamp_rms_m")))
fail = []
for s, off, on in zip(seeds, runs["off"], runs["on"]):
    if off["link"]["rest_holds"] != 0: fail.append("seed %s: stops made with --rest-stops off" % s)
    if on["link"]["rest_holds"] < 1: fail.append("seed %s: no rest stop made" % s)
    if not on["heading_at_stamp_max_deg"] < 3.0: fail.append("seed %s: heading max 3 deg or more" % s)
if not any(r["heading_at_stamp_max_deg"] >= 3.0 for r in runs["off"]):
    fail.append("no run passes 3 deg without the stops: this check cannot tell them apart")
if not mean("on", "heading_at_stamp_rms_deg") < 0.75 * mean("off", "heading_at_stamp_rms_deg"):
    fail.append("mean heading rms not cut by a quarter")
if not mean("on", "ate_at_stamp_rms_m") < mean("off", "ate_at_stamp_rms_m"):
    fail.append("mean trajectory error not lower")
for f in fail: print("FAIL: " + f)
sys.exit(1 if fail else 0)
PY
