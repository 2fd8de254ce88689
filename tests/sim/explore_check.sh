#!/usr/bin/env bash
# Exploration that finishes (issue 15): ROBOT explores WORLD of host_sim/worlds; the run fails when
# exploration says done with coverage under 0.95, when it does not finish within SIM_S simulated
# seconds, or on any collision. Prints the frontiers left and why.
# Usage: explore_check.sh SIM SOURCE_DIR TMP WORLD ROBOT [SIM_S] [SEED]
set -u
sim=$1; src=$2; tmp=$3; world=$4; robot=$5; secs=${6:-600}; seed=${7:-1}
rm -rf "$tmp"; mkdir -p "$tmp"
"$sim" --world "$src/host_sim/worlds/$world.yaml" --robot "$robot" --seed "$seed" \
  --max-sim-s "$secs" --progress-s 0 --out "$tmp/run" >"$tmp/run.out" 2>"$tmp/run.err" ||
  { echo "FAIL: the run failed"; tail -20 "$tmp/run.err"; exit 1; }
python3 - "$tmp/run/report.json" "$world $robot seed $seed" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
done, cov, hits = bool(r.get("exploration_done")), r["coverage"], r["collisions"]
ex = r.get("exploration") or {}
print("%s: done %s at %.0f s, coverage %.3f, %d collisions; %s"
      % (sys.argv[2], done, r["sim_time_s"], cov, hits, ex.get("reason", "")))
print("visits %d, approaches %d, sweeps %d, back-offs %d, goals given up %d"
      % (ex.get("visits", 0), ex.get("approaches", 0), ex.get("sweeps", 0), ex.get("back_offs", 0),
         ex.get("goals_given_up", 0)))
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
