#!/usr/bin/env bash
# handymap-sim CLI contract: exit codes (2 usage, 1 runtime), error texts naming the culprit, a
# short thesis-room run writing every output file (report.html with the accuracy figures), and
# --http on a busy port. Usage: runner_cli_check.sh SIM SOURCE_DIR TMP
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
expect 1 "--world takes a map_server YAML path, a suite world \(.*door_rooms.*\) or shared/NAME" --world nosuchworld
# A suite world by name (and a ../shared one as shared/NAME when ../shared exists) runs.
"$sim" --world lab_arena --max-sim-s 2 >"$tmp/out.txt" 2>"$tmp/err.txt" ||
  { echo "FAIL: --world lab_arena (a suite name)"; cat "$tmp/err.txt"; fail=1; }
if [ -f "$src/../shared/worlds/thesis_room.yaml" ]; then
  "$sim" --world shared/thesis_room --max-sim-s 2 >"$tmp/out.txt" 2>"$tmp/err.txt" ||
    { echo "FAIL: --world shared/thesis_room"; cat "$tmp/err.txt"; fail=1; }
fi
printf 'image: missing.pgm\nresolution: 0.01\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n' >"$tmp/bad.yaml"
expect 1 "bad\.yaml|missing\.pgm" --world "$tmp/bad.yaml"
# A short run of the main job's command line writes every output and prints report + preview.
"$sim" --world "$src/host_sim/worlds/thesis_room.yaml" --robot thesis --explore frontier --max-sim-s 20 \
  --out "$tmp/out" >"$tmp/out.txt" 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 0 ] || { echo "FAIL: short run exit $rc"; cat "$tmp/err.txt"; fail=1; }
for f in map.pgm map.yaml map.png counts.pgm trajectory.csv sensors.csv report.json report.html; do
  [ -s "$tmp/out/$f" ] || { echo "FAIL: $f missing"; fail=1; }
done
# report.html: report.json's accuracy figures as percentages, the map inlined, linked from stdout.
for k in coverage accuracy occupied_recall occupied_precision walls_as_free; do
  v=$(grep -oE "^  \"$k\": [-0-9.e]+" "$tmp/out/report.json" | awk '{print $2}')
  if [ -z "$v" ]; then echo "FAIL: report.json has no $k"; fail=1; continue; fi
  pct=$(awk -v v="$v" 'BEGIN { printf "%.1f %%", v * 100 }')
  grep -qF "<tr><th>$k</th><td>$pct</td></tr>" "$tmp/out/report.html" ||
    { echo "FAIL: report.html does not show $k = $pct"; fail=1; }
done
grep -q 'src="data:image/png;base64,' "$tmp/out/report.html" || { echo "FAIL: report.html has no map image"; fail=1; }
grep -q "outputs in $tmp/out/, report file://.*/report.html" "$tmp/out.txt" ||
  { echo "FAIL: the summary line does not link report.html"; fail=1; }
grep -q '"speedup"' "$tmp/out.txt" || { echo "FAIL: no report on stdout"; fail=1; }
grep -q "^map (50 mm cells" "$tmp/out.txt" || { echo "FAIL: no map preview on stdout"; fail=1; }
grep -q "R" "$tmp/out.txt" || { echo "FAIL: no robot in the preview"; fail=1; }
grep -q "handymap-sim: t=  10.0 s sim" "$tmp/err.txt" || { echo "FAIL: no progress line"; fail=1; }
# --http: a port taken by another program is a runtime error (1) before anything runs.
"$sim" --world "$src/host_sim/worlds/thesis_room.yaml" --max-sim-s 30 --realtime-factor 5 --progress-s 0 \
  --http 0 --http-linger 30 >"$tmp/busy.out" 2>"$tmp/busy.err" &
busy_pid=$!
port=""
for _ in $(seq 100); do
  port=$(grep -oE 'live view at http://127\.0\.0\.1:[0-9]+/' "$tmp/busy.out" | grep -oE '[0-9]+/$' | tr -d /)
  [ -n "$port" ] && break
  sleep 0.1
done
if [ -z "$port" ]; then
  echo "FAIL: handymap-sim --http 0 printed no URL"; cat "$tmp/busy.err"; fail=1
else
  expect 1 "--http $port: live view: cannot listen on 127\.0\.0\.1:$port" --world "$world" --max-sim-s 5 \
    --http "$port" --out "$tmp/busy-out"
  [ -e "$tmp/busy-out/report.json" ] && { echo "FAIL: the run went ahead despite the busy port"; fail=1; }
fi
kill -TERM "$busy_pid" 2>/dev/null; wait "$busy_pid" 2>/dev/null
expect 2 "--http-linger requires --http" --world "$world" --http-linger 5
expect 2 "handymap-bridge --http" --world "$world" --pty --http 0
expect 2 "--http" --world "$world" --http 70000
expect 2 "realtime-factor" --world "$world" --realtime-factor -1
exit $fail
