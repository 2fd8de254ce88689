#!/usr/bin/env bash
# handymap-sim CLI contract: exit codes (2 usage, 1 runtime), error texts naming the culprit, and
# a short thesis-room run writing every output file. Usage: runner_cli_check.sh SIM SOURCE_DIR TMP
set -u
sim=$1; src=$2; tmp=$3
rm -rf "$tmp"; mkdir -p "$tmp"
fail=0
expect() {  # expect CODE PATTERN ARGS...: exit code CODE and stderr matching PATTERN
  local code=$1 pat=$2; shift 2
  "$sim" "$@" >"$tmp/out.txt" 2>"$tmp/err.txt"
  local rc=$?
  if [ "$rc" != "$code" ] || ! grep -qE -- "$pat" "$tmp/err.txt"; then
    echo "FAIL: handymap-sim $* -> exit $rc (want $code), stderr:"; cat "$tmp/err.txt"; fail=1
  fi
}
world="$src/host_sim/worlds/lab_arena.yaml"
expect 2 "--bogus" --world "$world" --bogus
expect 2 "explore" --world "$world" --explore sideways
expect 2 "max-sim-s" --world "$world" --max-sim-s -3
expect 2 "--world is required" --max-sim-s 1
expect 2 "handyboard.*cannot run on this firmware.*servo" --world "$world" --robot handyboard
expect 2 "unknown robot preset" --world "$world" --robot rover
expect 1 "nope\.yaml" --world "$tmp/nope.yaml"
printf 'image: missing.pgm\nresolution: 0.01\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n' >"$tmp/bad.yaml"
expect 1 "bad\.yaml|missing\.pgm" --world "$tmp/bad.yaml"
# A short run of the main job's command line writes every output and prints report + preview.
"$sim" --world "$src/host_sim/worlds/thesis_room.yaml" --robot thesis --explore frontier --max-sim-s 20 \
  --out "$tmp/out" >"$tmp/out.txt" 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 0 ] || { echo "FAIL: short run exit $rc"; cat "$tmp/err.txt"; fail=1; }
for f in map.pgm map.yaml map.png counts.pgm trajectory.csv sensors.csv report.json; do
  [ -s "$tmp/out/$f" ] || { echo "FAIL: $f missing"; fail=1; }
done
grep -q '"speedup"' "$tmp/out.txt" || { echo "FAIL: no report on stdout"; fail=1; }
grep -q "^map (50 mm cells" "$tmp/out.txt" || { echo "FAIL: no map preview on stdout"; fail=1; }
grep -q "R" "$tmp/out.txt" || { echo "FAIL: no robot in the preview"; fail=1; }
grep -q "handymap-sim: t=  10.0 s sim" "$tmp/err.txt" || { echo "FAIL: no progress line"; fail=1; }
exit $fail
