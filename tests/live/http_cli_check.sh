#!/usr/bin/env bash
# --http on the command lines of handymap-sim and handymap-bridge: --http 0 prints the URL and
# serves the simulated run (map, true pose) and, during --http-linger, the final report; a port
# that is already taken is a clear error with the documented exit code (handymap-sim 1,
# handymap-bridge 6) before anything runs; SIGTERM ends the linger at once.
# Usage: http_cli_check.sh SIM BRIDGE SOURCE_DIR TMP   (needs curl)
set -u
sim=$1; bridge=$2; src=$3; tmp=$4
rm -rf "$tmp"; mkdir -p "$tmp"
fail=0
world="$src/host_sim/worlds/lab_arena.yaml"

# A run that keeps its port busy: 20 s simulated at 10x real time, then a long linger.
"$sim" --world "$world" --max-sim-s 20 --realtime-factor 10 --progress-s 0 --http 0 --http-linger 60 \
  --out "$tmp/a" >"$tmp/a.out" 2>"$tmp/a.err" &
a_pid=$!
url=""
for _ in $(seq 100); do
  url=$(grep -oE 'handymap-sim: live view at http://127\.0\.0\.1:[0-9]+/' "$tmp/a.out" | grep -oE 'http://.*')
  [ -n "$url" ] && break
  sleep 0.1
done
if [ -z "$url" ]; then
  echo "FAIL: handymap-sim --http 0 printed no URL"; cat "$tmp/a.out" "$tmp/a.err"; kill "$a_pid"; exit 1
fi
port=${url##*:}; port=${port%/}

# During the run: the map, the estimate and the true pose (the first publication comes with the
# first simulated steps).
state=""
# (Wait until the map has cells too: the first publications can come before the first sonar
# readings reach the map.)
for _ in $(seq 100); do
  state=$(curl -sf "${url}api/state")
  echo "$state" | grep -q '"truth":{' &&
    echo "$state" | grep -qE '"map":\{"res_m":[0-9.]+,"ox":-?[0-9]+,"oy":-?[0-9]+,"w":[1-9]' && break
  sleep 0.1
done
echo "$state" | grep -q '"truth":{"x"' || { echo "FAIL: no true pose on /api/state during the run"; fail=1; }
echo "$state" | grep -q '"pose":{"x"' || { echo "FAIL: no pose on /api/state during the run"; fail=1; }
echo "$state" | grep -qE '"map":\{"res_m":[0-9.]+,"ox":-?[0-9]+,"oy":-?[0-9]+,"w":[1-9]' ||
  { echo "FAIL: no map on /api/state during the run"; fail=1; }

# The same port again: a clear error, the runtime exit code, nothing run or written.
"$sim" --world "$world" --max-sim-s 5 --http "$port" --out "$tmp/b" >"$tmp/b.out" 2>"$tmp/b.err"
rc=$?
[ "$rc" = 1 ] || { echo "FAIL: handymap-sim --http $port (busy) exit $rc, want 1"; fail=1; }
grep -q "cannot listen on 127.0.0.1:$port" "$tmp/b.err" ||
  { echo "FAIL: handymap-sim busy-port message:"; cat "$tmp/b.err"; fail=1; }
[ -e "$tmp/b/report.json" ] && { echo "FAIL: handymap-sim ran despite the busy port"; fail=1; }
"$bridge" --port "$tmp/no-such-tty" --http "$port" --out "$tmp/c" >"$tmp/c.out" 2>"$tmp/c.err"
rc=$?
[ "$rc" = 6 ] || { echo "FAIL: handymap-bridge --http $port (busy) exit $rc, want 6"; fail=1; }
grep -q "cannot listen on 127.0.0.1:$port" "$tmp/c.err" ||
  { echo "FAIL: handymap-bridge busy-port message:"; cat "$tmp/c.err"; fail=1; }

# After the run: the final report (with the accuracy figures) stays served during the linger.
final=""
for _ in $(seq 150); do
  final=$(curl -sf "${url}api/state")
  echo "$final" | grep -q '"coverage":' && break
  final=""
  sleep 0.2
done
[ -n "$final" ] || { echo "FAIL: the final report never reached /api/state"; fail=1; }
for _ in $(seq 50); do grep -q "stays up for 60 s" "$tmp/a.err" && break; sleep 0.1; done
grep -q "stays up for 60 s" "$tmp/a.err" || { echo "FAIL: no linger notice"; fail=1; }
curl -sf "${url}api/health" | grep -q '"ok":true' || { echo "FAIL: not serving during the linger"; fail=1; }
[ -s "$tmp/a/report.html" ] || { echo "FAIL: no report.html"; fail=1; }
grep -q "report file://.*/report.html" "$tmp/a.out" || { echo "FAIL: summary line does not link report.html"; fail=1; }

# SIGTERM ends the linger (exit 0: the run itself was complete) and the port is released.
t0=$(date +%s%N)
kill -TERM "$a_pid"
wait "$a_pid"; rc=$?
ms=$(( ($(date +%s%N) - t0) / 1000000 ))
[ "$rc" = 0 ] || { echo "FAIL: handymap-sim exit $rc after SIGTERM during the linger"; fail=1; }
[ "$ms" -lt 3000 ] || { echo "FAIL: SIGTERM took $ms ms to end the linger"; fail=1; }
curl -sf "${url}api/health" >/dev/null && { echo "FAIL: still serving after exit"; fail=1; }
if [ "$fail" != 0 ]; then echo "--- first run stderr"; cat "$tmp/a.err"; fi
exit $fail
