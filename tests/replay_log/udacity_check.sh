#!/usr/bin/env bash
# replay_log.udacity: the Udacity RoboND 8-sonar recording (exact poses) imported, mapped by the
# bridge's sonar model at the upstream's 100 mm cells, and compared cell by cell with the map of
# the upstream's own algorithm (tests/replay_log/udacity_reference.py); bad logs are refused with
# the file and line and leave no output.
# Usage: udacity_check.sh BRIDGE SOURCE_DIR SHARED_DIR TMP_DIR
set -u
. "$(dirname "$0")/common.sh" "$@" udacity-8sonar-poses measurement.txt

python3 "$src/tools/import-log" udacity "$data" "$tmp/udacity.csv"
check "import-log udacity" $?
"$bridge" --replay-log "$tmp/udacity.csv" --cell-mm 100 --out "$tmp/map"
check "handymap-bridge --replay-log" $?
for f in map.pgm map.yaml map.png report.json report.html; do
  [ -s "$tmp/map/$f" ]; check "wrote $f" $?
done
python3 "$src/tests/replay_log/udacity_reference.py" "$data" "$tmp/map/map.yaml" >"$tmp/agree.json"
check "reference map computed" $?
cat "$tmp/agree.json"
python3 - "$tmp/map/report.json" "$tmp/agree.json" <<'PY' || fail=1
import json, sys
r = json.load(open(sys.argv[1])); a = json.load(open(sys.argv[2]))
ok = True
def check(cond, what):
    global ok
    print(("ok: " if cond else "FAIL: ") + what)
    ok = ok and cond
check(r["rows"] == 413 and r["readings"] == 413 * 8, "413 rows, 8 readings each (%d, %d)" % (r["rows"], r["readings"]))
check(r["no_echoes"] > 0 and r["echoes"] > r["no_echoes"], "5110 read as no echo (%d of %d)" % (r["no_echoes"], r["readings"]))
check(20.0 < r["path_m"] < 30.0, "path %.1f m (the poses span 16.9 x 9.7 m)" % r["path_m"])
check(a["both_known"] >= 5000, "cells known in both maps: %d" % a["both_known"])
check(a["agreement"] >= 0.90, "free/occupied agreement with the upstream model: %.3f" % a["agreement"])
check(a["our_occupied_near_reference_occupied"] >= 0.65,
      "our occupied cells within a cell of the reference's: %.3f" % a["our_occupied_near_reference_occupied"])
sys.exit(0 if ok else 1)
PY

# Bad logs: refused with file and line, exit 2, nothing written.
sed '20s/.*/0.5,abc,0,0,1,1,1,1,1,1,1,1/' "$tmp/udacity.csv" >"$tmp/bad_number.csv"
"$bridge" --replay-log "$tmp/bad_number.csv" --out "$tmp/bad1" 2>"$tmp/bad1.err"
rc=$?
[ "$rc" = 2 ] && grep -q "bad_number.csv:20: field 2 ('abc') is not a number" "$tmp/bad1.err" && [ ! -e "$tmp/bad1" ]
st=$?
check "a bad number: exit $rc, $(cat "$tmp/bad1.err")" $st
sed '30s/,[^,]*$//' "$tmp/udacity.csv" >"$tmp/short_row.csv"
"$bridge" --replay-log "$tmp/short_row.csv" --out "$tmp/bad2" 2>"$tmp/bad2.err"
rc=$?
[ "$rc" = 2 ] && grep -q "short_row.csv:30: expected 12 fields, got 11" "$tmp/bad2.err" && [ ! -e "$tmp/bad2" ]
st=$?
check "a short row: exit $rc, $(cat "$tmp/bad2.err")" $st
tail -n +2 "$tmp/udacity.csv" >"$tmp/no_magic.csv"
"$bridge" --replay-log "$tmp/no_magic.csv" --out "$tmp/bad3" 2>"$tmp/bad3.err"
rc=$?
[ "$rc" = 2 ] && grep -q "no_magic.csv:1: not a HandyMap range log" "$tmp/bad3.err"
check "not a range log: exit $rc" $?
"$bridge" --replay-log "$tmp/udacity.csv" --port /dev/null --out "$tmp/bad4" 2>"$tmp/bad4.err"
rc=$?
[ "$rc" = 2 ] && grep -q "exclude each other" "$tmp/bad4.err"
check "--replay-log with --port: exit $rc" $?
python3 "$src/tools/import-log" udacity "$tmp/nowhere" "$tmp/x.csv" 2>"$tmp/imp.err"
rc=$?
[ "$rc" = 2 ] && grep -q "measurement.txt" "$tmp/imp.err"
st=$?
check "import-log on a missing folder: exit $rc, $(cat "$tmp/imp.err")" $st
exit $fail
