#!/usr/bin/env bash
# Map-based correction (issue 13), whole system: the thesis robot explores WORLD with --slam off
# and on, seeds SEEDS (two runs at a time). With it the bridge must apply matches in every run, the
# exported map must not starve the explorer (it takes every reading at once; the matcher's own
# layer lags one stretch: every run done, coverage within 0.05 of the run without; when it starved,
# the explorer found no frontier and stopped after 4 s), and the end
# error averaged over the seeds must be smaller than without. Averaged because a trajectory is
# chaotic: one byte more in a Hello moves every later event, and a single seed's end error can go
# either way (corridor_loop seed 3: 0.208 -> 0.045 m before, 0.089 -> 0.107 m after that change).
# tools/quality --extra="--slam on" gives the whole suite (docs/slam.md).
# Usage: slam_check.sh SIM SOURCE_DIR TMP [WORLD] [SEEDS] [SIM_S]
set -u
sim=$1; src=$2; tmp=$3; world=${4:-corridor_loop}; seeds=${5:-"1 2 3"}; secs=${6:-1200}
rm -rf "$tmp"; mkdir -p "$tmp"
run() {  # run SEED MODE
  "$sim" --world "$src/host_sim/worlds/$world.yaml" --robot thesis --seed "$1" \
    --max-sim-s "$secs" --slam "$2" --progress-s 0 --out "$tmp/$2_$1" \
    >"$tmp/$2_$1.out" 2>"$tmp/$2_$1.err"
}
for seed in $seeds; do
  run "$seed" off & a=$!
  run "$seed" on & b=$!
  wait $a || { echo "FAIL: seed $seed, --slam off"; cat "$tmp/off_$seed.err"; exit 1; }
  wait $b || { echo "FAIL: seed $seed, --slam on"; cat "$tmp/on_$seed.err"; exit 1; }
done
python3 - "$tmp" $seeds <<'PY'
import json, sys
tmp, seeds = sys.argv[1], sys.argv[2:]
fail, ends = [], {"off": [], "on": []}
for seed in seeds:
    off, on = (json.load(open("%s/%s_%s/report.json" % (tmp, s, seed))) for s in ("off", "on"))
    for name, r in (("off", off), ("on", on)):
        s = r["slam"]
        ends[name].append(r["estimate_error_m"])
        print("seed %s slam %-3s: done %s at %.0f s, coverage %.3f, walls as free %.3f, end error "
              "%.3f m, largest %.3f m, heading max %.2f deg, matches applied %d of %d tried"
              % (seed, name, r["exploration_done"], r["sim_time_s"], r["coverage"],
                 r["walls_as_free"], r["estimate_error_m"], r["max_estimate_error_m"],
                 r["heading_at_stamp_max_deg"], s["matches_applied"], s["matches_tried"]))
    if off["slam"]["matches_tried"] != 0: fail.append("seed %s: matches tried with --slam off" % seed)
    if on["slam"]["matches_applied"] < 3: fail.append("seed %s: fewer than 3 matches applied" % seed)
    if not on["exploration_done"]: fail.append("seed %s: --slam on did not finish" % seed)
    if on["coverage"] < off["coverage"] - 0.05:
        fail.append("seed %s: coverage %.3f with --slam on, %.3f without: the map starves the "
                    "explorer" % (seed, on["coverage"], off["coverage"]))
mean = {k: sum(v) / len(v) for k, v in ends.items()}
print("mean end error over seeds %s: off %.3f m, on %.3f m" % (" ".join(seeds), mean["off"], mean["on"]))
if not mean["on"] < mean["off"]:
    fail.append("the mean end error is not smaller with --slam on")
for f in fail: print("FAIL:", f)
sys.exit(1 if fail else 0)
PY
