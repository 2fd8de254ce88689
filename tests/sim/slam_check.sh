#!/usr/bin/env bash
# Map-based correction (issue 13), whole system: the thesis robot explores WORLD (seed SEED) with
# --slam off and on. With it the bridge must apply matches, the exported map must not starve the
# explorer (it takes every reading at once; the matcher's own layer lags one stretch), and the
# pose must end nearer the truth than without it. One seed, so the check is on this run only;
# tools/quality --extra="--slam on" gives the suite (docs/slam.md).
# Usage: slam_check.sh SIM SOURCE_DIR TMP [WORLD] [SEED] [SIM_S]
set -u
sim=$1; src=$2; tmp=$3; world=${4:-corridor_loop}; seed=${5:-3}; secs=${6:-1200}
rm -rf "$tmp"; mkdir -p "$tmp"
pids=()
for s in off on; do
  "$sim" --world "$src/host_sim/worlds/$world.yaml" --robot thesis --seed "$seed" \
    --max-sim-s "$secs" --slam "$s" --progress-s 0 --out "$tmp/$s" >"$tmp/$s.out" 2>"$tmp/$s.err" &
  pids+=($!)
done
for i in 0 1; do
  wait "${pids[$i]}" || { echo "FAIL: run $i"; cat "$tmp"/*.err; exit 1; }
done
python3 - "$tmp" <<'PY'
import json, sys
tmp = sys.argv[1]
off, on = (json.load(open("%s/%s/report.json" % (tmp, s))) for s in ("off", "on"))
for name, r in (("off", off), ("on", on)):
    s = r["slam"]
    print("slam %-3s: done %s at %.0f s, coverage %.3f, walls as free %.3f, end error %.3f m, "
          "largest %.3f m, heading max %.2f deg, matches applied %d of %d tried"
          % (name, r["exploration_done"], r["sim_time_s"], r["coverage"], r["walls_as_free"],
             r["estimate_error_m"], r["max_estimate_error_m"], r["heading_at_stamp_max_deg"],
             s["matches_applied"], s["matches_tried"]))
fail = []
if off["slam"]["matches_tried"] != 0: fail.append("matches tried with --slam off")
if on["slam"]["matches_applied"] < 3: fail.append("fewer than 3 matches applied")
if not on["exploration_done"] or on["coverage"] < 0.95:
    fail.append("with --slam on the exploration did not finish with coverage >= 0.95")
if not on["estimate_error_m"] < off["estimate_error_m"]:
    fail.append("the end error is not smaller with --slam on")
if not on["max_estimate_error_m"] < off["max_estimate_error_m"]:
    fail.append("the largest error is not smaller with --slam on")
for f in fail: print("FAIL:", f)
sys.exit(1 if fail else 0)
PY
