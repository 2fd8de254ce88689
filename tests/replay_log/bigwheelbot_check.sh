#!/usr/bin/env bash
# replay_log.bigwheelbot: the ten Big Wheel Bot garden runs (encoder deltas, MPU6050 yaw, front and
# rear sonar) imported and mapped through --replay-log. No ground truth: each run's row count,
# path length and end point must be PROVENANCE.md's sanity table (the same dead reckoning computed
# independently there), and each map must hold free space along the path and echoes off it.
# Usage: bigwheelbot_check.sh BRIDGE SOURCE_DIR SHARED_DIR TMP_DIR
set -u
. "$(dirname "$0")/common.sh" "$@" bigwheelbot-sonar-imu-odom PROVENANCE.md
# run rows path_m end_x end_y (PROVENANCE.md, "Sanity numbers")
while read -r run rows path ex ey; do
  name=$(basename "$run")
  if ! python3 "$src/tools/import-log" bigwheelbot "$data/$run" "$tmp/$name.csv" >/dev/null ||
     ! "$bridge" --replay-log "$tmp/$name.csv" --out "$tmp/$name" 2>/dev/null; then
    echo "FAIL: $run: import or replay"; fail=1; continue
  fi
  python3 - "$tmp/$name.csv" "$tmp/$name/report.json" "$run" "$rows" "$path" "$ex" "$ey" <<'PY' || fail=1
import json, math, sys
csv, rep, run = sys.argv[1], sys.argv[2], sys.argv[3]
rows, path, ex, ey = int(sys.argv[4]), float(sys.argv[5]), float(sys.argv[6]), float(sys.argv[7])
r = json.load(open(rep))
last = [l for l in open(csv) if l[:1].isdigit()][-1].split(",")
end = (float(last[1]), float(last[2]))
problems = []
if r["rows"] != rows: problems.append("rows %d, want %d" % (r["rows"], rows))
if abs(r["path_m"] - path) > 0.1: problems.append("path %.2f m, want %.1f" % (r["path_m"], path))
if math.hypot(end[0] - ex, end[1] - ey) > 0.02:
    problems.append("end (%.2f, %.2f), want (%.2f, %.2f)" % (end[0], end[1], ex, ey))
if r["known_cells"] < 500: problems.append("%d cells known" % r["known_cells"])
if r["occupied_cells"] < 20: problems.append("%d cells occupied" % r["occupied_cells"])
if not 0 < r["no_echoes"] + r["echoes"] == r["readings"] == 2 * rows:
    problems.append("readings %d, echoes %d, no echo %d" % (r["readings"], r["echoes"], r["no_echoes"]))
print("%s: %s: %d rows, path %.1f m, end (%.2f, %.2f), %d cells known, %d occupied" % (
    "FAIL" if problems else "ok", run, r["rows"], r["path_m"], end[0], end[1], r["known_cells"],
    r["occupied_cells"]) + ("; " + "; ".join(problems) if problems else ""))
sys.exit(1 if problems else 0)
PY
done <<'TABLE'
Mapping/Garden_04_04_20 1474 67.9 16.48 14.50
Mapping/Garden_04_04_20_2 1512 80.4 0.96 0.36
Mapping/Garden_09_04_20 1541 84.7 -18.93 -8.84
Mapping/Garden_10_04_20 1666 71.2 -0.37 0.76
Mapping/Garden_15_03_20 864 58.4 1.26 2.69
Mapping/Garden_27_03_20 652 35.6 -0.10 -0.73
Mapping/Garden_27_03_20_2 572 36.6 0.90 -0.62
Mapping/Garden_27_03_20_3 871 62.2 1.05 -0.31
Pangolin/Garden_long 786 28.9 -0.18 -1.27
Pangolin/Garden_small 424 10.2 -0.30 -0.45
TABLE
# A damaged line is refused with its line number.
sed '5s/.*/0,0,abc,1,1,1,1,1,1/' "$data/Pangolin/Garden_small/Data.txt" >"$tmp/bad.txt"
mkdir -p "$tmp/badrun" && mv "$tmp/bad.txt" "$tmp/badrun/Data.txt"
python3 "$src/tools/import-log" bigwheelbot "$tmp/badrun" "$tmp/bad.csv" 2>"$tmp/bad.err"
rc=$?
if [ "$rc" = 2 ] && grep -q "Data.txt:5: not an integer" "$tmp/bad.err"; then
  echo "ok: a damaged line refused: $(cat "$tmp/bad.err")"
else
  echo "FAIL: a damaged line: exit $rc"; fail=1
fi
exit $fail
