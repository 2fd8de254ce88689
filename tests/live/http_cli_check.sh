#!/usr/bin/env bash
# --http on the command lines of handymap-sim and handymap-bridge: --http 0 prints the URL and
# serves the simulated run (map, true pose) and, during --http-linger, the final report; a port
# that is already taken is a clear error with the documented exit code (handymap-sim 1,
# handymap-bridge 6) before anything runs; SIGTERM ends the linger at once. --http-bind: a bad
# address or token and a --http-bind / --http-token without what it needs are usage errors (exit 2)
# of both programs; on another loopback address (127.0.0.2) handymap-sim prints its URL with a
# generated token and handymap-bridge with the given one, and /api/ answers 401 without it.
# Usage: http_cli_check.sh SIM BRIDGE SOURCE_DIR TMP   (needs curl and python3, for a pty)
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
  echo "$final" | grep -q '"stop_reason":' && break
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
# --http-bind and --http-token: usage errors, the same for both programs.
given="given-token-0123456789abcdef"
usage_case() {  # usage_case WANT_IN_STDERR ARGS...
  local want=$1; shift
  for prog in "$sim" "$bridge"; do
    local name; name=$(basename "$prog")
    if [ "$name" = "${bridge##*/}" ]; then "$prog" --port "$tmp/no-such-tty" "$@" >"$tmp/u.out" 2>"$tmp/u.err"
    else "$prog" --world "$world" --max-sim-s 1 "$@" --out "$tmp/u" >"$tmp/u.out" 2>"$tmp/u.err"; fi
    local rc=$?
    [ "$rc" = 2 ] || { echo "FAIL: $name $*: exit $rc, want 2"; fail=1; }
    grep -qF -- "$want" "$tmp/u.err" "$tmp/u.out" || { echo "FAIL: $name $*: no '$want' in:"; cat "$tmp/u.err"; fail=1; }
  done
}
usage_case "--http-bind pi.local: not a numeric IP address" --http 0 --http-bind pi.local
usage_case "--http-bind needs --http PORT" --http-bind 0.0.0.0
usage_case "--http-token needs --http-bind ADDR" --http 0 --http-token "$given"
usage_case "--http-token: 16 to 256 characters" --http 0 --http-bind 127.0.0.2 --http-token short

# handymap-sim on 127.0.0.2: a generated token (32 hex digits) printed with the URL; 401 without it.
"$sim" --world "$world" --max-sim-s 5 --progress-s 0 --http 0 --http-bind 127.0.0.2 --http-linger 30 \
  --out "$tmp/t" >"$tmp/t.out" 2>"$tmp/t.err" &
t_pid=$!
turl=""
for _ in $(seq 100); do
  turl=$(grep -oE 'live view at http://127\.0\.0\.2:[0-9]+/\?token=[0-9a-f]{32}$' "$tmp/t.out" | grep -oE 'http://.*')
  [ -n "$turl" ] && break
  sleep 0.1
done
if [ -z "$turl" ]; then
  echo "FAIL: handymap-sim --http-bind 127.0.0.2 printed no URL with a generated token:"; cat "$tmp/t.out" "$tmp/t.err"; fail=1
else
  base=${turl%%\?*}; tok=${turl##*token=}
  code=$(curl -s -o /dev/null -w '%{http_code}' "${base}api/state")
  [ "$code" = 401 ] || { echo "FAIL: handymap-sim on 127.0.0.2: /api/state without the token: $code, want 401"; fail=1; }
  code=$(curl -s -o /dev/null -w '%{http_code}' -H "Authorization: Bearer $tok" "${base}api/state")
  [ "$code" = 200 ] || { echo "FAIL: handymap-sim on 127.0.0.2: /api/state with the token: $code, want 200"; fail=1; }
  code=$(curl -s -o /dev/null -w '%{http_code}' "${base}")
  [ "$code" = 200 ] || { echo "FAIL: handymap-sim on 127.0.0.2: the page: $code, want 200"; fail=1; }
fi
kill -TERM "$t_pid" 2>/dev/null; wait "$t_pid" 2>/dev/null

# handymap-bridge on 127.0.0.2 with --http-token, on a pseudo-terminal nobody answers.
python3 -c 'import os, pty, sys, time
m, s = pty.openpty()
print(os.ttyname(s), flush=True)
time.sleep(30)' >"$tmp/pty.out" &
pty_pid=$!
tty=""
for _ in $(seq 50); do tty=$(head -n1 "$tmp/pty.out"); [ -n "$tty" ] && break; sleep 0.1; done
"$bridge" --port "$tty" --max-s 20 --http 0 --http-bind 127.0.0.2 --http-token "$given" --out "$tmp/br" \
  >"$tmp/br.out" 2>"$tmp/br.err" &
br_pid=$!
burl=""
for _ in $(seq 100); do
  burl=$(grep -oE "live view at http://127\.0\.0\.2:[0-9]+/\?token=$given\$" "$tmp/br.out" | grep -oE 'http://.*')
  [ -n "$burl" ] && break
  sleep 0.1
done
if [ -z "$burl" ]; then
  echo "FAIL: handymap-bridge --http-bind 127.0.0.2 --http-token printed no URL with its token:"
  cat "$tmp/br.out" "$tmp/br.err"; fail=1
else
  base=${burl%%\?*}
  code=$(curl -s -o /dev/null -w '%{http_code}' "${base}api/health")
  [ "$code" = 401 ] || { echo "FAIL: handymap-bridge on 127.0.0.2: /api/health without the token: $code, want 401"; fail=1; }
  code=$(curl -s -o /dev/null -w '%{http_code}' "${base}api/health?token=$given")
  [ "$code" = 200 ] || { echo "FAIL: handymap-bridge on 127.0.0.2: /api/health with the token: $code, want 200"; fail=1; }
fi
kill -TERM "$br_pid" 2>/dev/null; wait "$br_pid" 2>/dev/null
kill "$pty_pid" 2>/dev/null; wait "$pty_pid" 2>/dev/null

if [ "$fail" != 0 ]; then echo "--- first run stderr"; cat "$tmp/a.err"; fi
exit $fail
