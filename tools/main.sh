#!/usr/bin/env bash
# HandyMap's main job (README command 1): install what is needed, build, and let the simulated
# thesis robot explore the thesis room with the real firmware and bridge until no frontier is left;
# writes out/ (map.pgm, map.yaml, map.png, counts.pgm, cells.csv, trajectory.csv, sensors.csv,
# report.json, report.html) and prints the report and a text preview of the map.
# While it runs, the live view is served on loopback (the URL is printed): the run is paced at
# HM_REALTIME simulated seconds per wall second (default 10, 0 = as fast as possible) and the page
# stays up HM_LINGER seconds after the end (default 15; Ctrl-C ends it). HM_HTTP_PORT picks the
# port (default 0 = any free one; "off" = no live view). Extra arguments go to handymap-sim
# (e.g. --seed 7, --world host_sim/worlds/lab_arena.yaml).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
cmake --preset host-release >/dev/null
cmake --build --preset host-release --target handymap-sim handymap-bridge
live=()
if [ "${HM_HTTP_PORT:-0}" != "off" ]; then
  live=(--http "${HM_HTTP_PORT:-0}" --http-linger "${HM_LINGER:-15}")
  if [ "${HM_REALTIME:-10}" != "0" ]; then live+=(--realtime-factor "${HM_REALTIME:-10}"); fi
fi
exec build/host-release/bin/handymap-sim --world host_sim/worlds/thesis_room.yaml --robot thesis \
  --explore frontier --out out "${live[@]}" "$@"
