#!/usr/bin/env bash
# HandyMap's main job (README command 1): install what is needed, build, and let the simulated
# thesis robot explore the thesis room with the real firmware and bridge; writes out/ (map.pgm,
# map.yaml, map.png, counts.pgm, trajectory.csv, sensors.csv, report.json) and prints the report
# and a text preview of the map. Extra arguments go to handymap-sim (e.g. --seed 7 --http 8080).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
cmake --preset host-release >/dev/null
cmake --build --preset host-release --target handymap-sim handymap-bridge
exec build/host-release/bin/handymap-sim --world host_sim/worlds/thesis_room.yaml --robot thesis \
  --explore frontier --out out "$@"
