#!/usr/bin/env bash
# Exploration through a 0.6 m door (issue 15): the thesis robot explores door_rooms (two rooms, one
# 0.6 m door, 5 x 2.4 m); the run fails when exploration says done with coverage under 0.95, when
# it does not finish within the cap, or on any collision. Prints the frontiers left and why.
# Usage: explore_doors_check.sh SIM SOURCE_DIR TMP [SIM_S] [SEED]
set -u
sim=$1; src=$2; tmp=$3; secs=${4:-600}; seed=${5:-1}
rm -rf "$tmp"; mkdir -p "$tmp"
"$sim" --world "$src/host_sim/worlds/door_rooms.yaml" --robot thesis --seed "$seed" \
  --max-sim-s "$secs" --progress-s 0 --out "$tmp/run" >"$tmp/run.out" 2>"$tmp/run.err" ||
  { echo "FAIL: the run failed"; tail -20 "$tmp/run.err"; exit 1; }
python3 - "$tmp/run/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
done, cov, hits = bool(r.get("exploration_done")), r["coverage"], r["collisions"]
ex = r.get("exploration") or {}
print("door_rooms: done %s at %.0f s, coverage %.3f, %d collisions; %s"
      % (done, r["sim_time_s"], cov, hits, ex.get("reason", "")))
print("frontiers left: %s" % json.dumps(ex.get("left", {})))
fail = False
if done and cov < 0.95:
    print("FAIL: exploration said done with coverage %.3f < 0.95" % cov); fail = True
if not done:
    print("FAIL: exploration did not finish within %.0f s" % r["sim_time_s"]); fail = True
if hits > 0:
    print("FAIL: %d collisions" % hits); fail = True
sys.exit(1 if fail else 0)
PY
