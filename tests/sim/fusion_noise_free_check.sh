#!/usr/bin/env bash
# The fusion adds no error to perfect inputs (issue 13): the noise-free robot explores the shared
# office loop, with pose corrections off and on; the fused pose must stay within 1 cm of the
# firmware's own odometry error, both scored against the truth at the fused pose's time (the
# Telemetry it comes from; the run stops while the robot drives), and the gyro bias (0) must
# not be "learnt". Usage: fusion_noise_free_check.sh SIM SOURCE_DIR TMP [SIM_S]
set -u
sim=$1; src=$2; tmp=$3; secs=${4:-150}
rm -rf "$tmp"; mkdir -p "$tmp"
world="$src/../shared/worlds/office_loop.yaml"
[ -f "$world" ] || world="$src/host_sim/worlds/corridor_loop.yaml"
for hz in 0 2; do
  "$sim" --world "$world" --robot thesis_ideal --seed 1 --max-sim-s "$secs" \
    --pose-hz "$hz" --progress-s 0 --out "$tmp/p$hz" >"$tmp/p$hz.out" 2>"$tmp/p$hz.err" ||
    { echo "FAIL: run with --pose-hz $hz"; cat "$tmp/p$hz.err"; exit 1; }
done
python3 - "$tmp/p0/report.json" "$tmp/p2/report.json" <<'PY'
import json, sys
p0, p2 = (json.load(open(f)) for f in sys.argv[1:3])
fail = False
for name, r in (("pose corrections off", p0), ("pose corrections on", p2)):
    est, odo = r["estimate_error_at_stamp_m"], r["odometry_error_at_stamp_m"]
    ref = min(odo, p0["odometry_error_at_stamp_m"])  # with corrections the firmware follows the fusion
    bias = r["ekf"]["gyro_bias_rad_s"]
    print("%s: fused %.4f m, odometry %.4f m (reference %.4f m), bias %.1e rad/s, %.0f s, %d rest intervals"
          % (name, est, odo, ref, bias, r["sim_time_s"], r["link"]["rest_intervals"]))
    if est > ref + 0.01:
        print("FAIL: fused error exceeds the odometry's by more than 1 cm"); fail = True
    if abs(bias) > 1e-6:
        print("FAIL: a zero gyro bias was estimated as %.2e rad/s" % bias); fail = True
    # Over the whole run, each estimate against the truth of its own time: perfect inputs give a
    # heading error at the encoder quantum, not the 20-40 deg of the Telemetry latency.
    head = r.get("heading_at_stamp_max_deg")
    print("  trajectory at the estimates' stamps: rms %.4f m, heading max %s deg"
          % (r.get("ate_at_stamp_rms_m", float("nan")), head))
    if head is None or head > 1.0:
        print("FAIL: heading error at the estimates' stamps above 1 deg (or missing)"); fail = True
sys.exit(1 if fail else 0)
PY
