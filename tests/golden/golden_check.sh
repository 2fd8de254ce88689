#!/usr/bin/env bash
# Golden runs (PX4-style change indication).
#  - replay/: each recorded sensors.csv is replayed through the firmware and the bridge (no world
#    simulation), and the SHA-256 of the replay's map.pgm, counts.pgm and trajectory.csv must equal
#    the committed CASE.sha256.
#  - sim/: each CASE.args is a short live simulation (world, robot, firmware, bridge); its map.pgm,
#    counts.pgm, trajectory.csv and sensors.csv hashes must equal CASE.sha256.
# A change that alters them is not a refactoring: regenerate with --update and say why in the
# commit. Cases whose name contains "uno" run on the reduced (Uno) firmware build.
# Usage: golden_check.sh SIM_BIN SIM_UNO_BIN SOURCE_DIR TMP_DIR [--update]
set -euo pipefail
sim=$1 sim_uno=$2 src=$3 tmp=$4 update=${5:-}
dir="$src/tests/golden/replay"
rm -rf "$tmp" && mkdir -p "$tmp"
fail=0
for csv in "$dir"/*.sensors.csv; do
  name=$(basename "$csv" .sensors.csv)
  bin=$sim
  [[ $name == *uno* ]] && bin=$sim_uno
  out="$tmp/$name"
  if ! (cd "$src" && "$bin" --replay "$csv" --out "$out" --progress-s 0 >"$tmp/$name.log" 2>&1); then
    echo "replay $name failed:"; tail -5 "$tmp/$name.log"; fail=1; continue
  fi
  got=$(cd "$out" && sha256sum map.pgm counts.pgm trajectory.csv)
  if [[ $update == --update ]]; then
    printf '%s\n' "$got" >"$dir/$name.sha256"
    echo "updated $name.sha256"
  elif [[ "$got" != "$(cat "$dir/$name.sha256")" ]]; then
    echo "golden replay $name changed:"; diff <(printf '%s\n' "$got") "$dir/$name.sha256" || true
    fail=1
  else
    echo "golden replay $name: identical"
  fi
done
for args in "$src"/tests/golden/sim/*.args; do
  name=$(basename "$args" .args)
  bin=$sim
  [[ $name == *uno* ]] && bin=$sim_uno
  out="$tmp/sim_$name"
  read -r -a argv <"$args"
  if ! (cd "$src" && "$bin" "${argv[@]}" --out "$out" --progress-s 0 >"$tmp/sim_$name.log" 2>&1); then
    echo "sim run $name failed:"; tail -5 "$tmp/sim_$name.log"; fail=1; continue
  fi
  got=$(cd "$out" && sha256sum map.pgm counts.pgm trajectory.csv sensors.csv)
  want="$src/tests/golden/sim/$name.sha256"
  if [[ $update == --update ]]; then
    printf '%s\n' "$got" >"$want"
    echo "updated sim/$name.sha256"
  elif [[ "$got" != "$(cat "$want")" ]]; then
    echo "golden sim run $name changed:"; diff <(printf '%s\n' "$got") "$want" || true
    fail=1
  else
    echo "golden sim run $name: identical"
  fi
done
exit $fail
