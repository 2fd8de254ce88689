#!/usr/bin/env bash
# mission.sh AVRSIM_EXE FIRMWARE_ELF WORLD_YAML OUT_DIR [SIM_S [BOARD SONARS]]
# A short mission of the real firmware image on the emulated ATmega2560 (handymap-avrsim with the
# bridge in-process), then checks its report.json against what the harness itself injected:
#   - a Hello with this build's protocol version and schema hash, from BOARD (mega2560) with
#     SONARS (8) sonars;
#   - Telemetry at (nearly) its 100 ms rate, no rejected frames;
#   - sonar readings: enough Ok readings, all within 20..4000 mm, >= 80 % within 3 % + 15 mm of
#     an echo width the harness drove on that sensor's pin;
#   - the robot moved (encoder edges driven, distance > 5 cm) and the firmware's encoder totals
#     follow the simulated wheels (within 10 % + 400 counts: Telemetry is up to 100 ms old);
#   - one boot, no watchdog reset, the CPU never stopped;
#   - the painted stack was never exhausted (>= 64 B untouched) and the firmware's own StatusLog
#     free-stack figure is not below the harness's measurement (both read the same paint).
# A missing ELF fails with a message (build the avr-mega2560 preset first: tools/test.sh does).
set -euo pipefail
exe=$1 elf=$2 world=$3 out=$4 sim_s=${5:-10} board=${6:-mega2560} sonars=${7:-8}
if [ ! -f "$elf" ]; then
  echo "avrsim mission: FAIL firmware image $elf not found; build it first:" >&2
  echo "  cmake --preset avr-mega2560 && cmake --build --preset avr-mega2560  (or tools/test.sh)" >&2
  exit 1
fi
rm -rf "$out"
"$exe" --world "$world" --elf "$elf" --max-sim-s "$sim_s" --progress-s 0 --out "$out" > "$out.stdout" 2>&1 || {
  echo "avrsim mission: FAIL handymap-avrsim exited with $?" >&2; tail -20 "$out.stdout" >&2; exit 1; }
python3 - "$out/report.json" "$sim_s" "$board" "$sonars" <<'PY'
import json, sys
rep = json.load(open(sys.argv[1]))
sim_s = float(sys.argv[2])
board, sonars = sys.argv[3], int(sys.argv[4])
a = rep["avr"]
fails = []
def check(ok, what):
    print(("  ok    " if ok else "  FAIL  ") + what)
    if not ok:
        fails.append(what)
h, fr, so, en, fw, st = a["hello"], a["frames"], a["sonar"], a["encoders"], a["firmware"], a["stack"]
check(h["received"] >= 1 and h["valid"], "Hello received with matching protocol version / schema hash (%d received)" % h["received"])
check(h["board_name"] == board and h["sonar_count"] == sonars, "Hello from board %r with %d sonars" % (h["board_name"], h["sonar_count"]))
# Telemetry every 200 ms in the reduced (Uno) build, else 100 ms; a Telemetry that finds the
# transmit ring full is dropped. The Uno's ring was 64 B, one largest frame: this mission got 34 to
# 38 of its 50 Telemetry frames through; at 128 B (issue 16: rings sized from measured peaks) 44.
rate, share = (5, 0.8) if board == "uno" else (10, 0.8)
check(fr["telemetry"] >= int(sim_s * rate * share), "telemetry frames: %d in %.0f s (%d ms period)" % (fr["telemetry"], sim_s, 1000 // rate))
check(fr["rejected"] == 0 and fr["decode_errors"] == 0, "no rejected or undecodable frames (%d / %d)" % (fr["rejected"], fr["decode_errors"]))
check(so["triggers"] > 0 and so["short_triggers"] == 0, "trigger pulses >= 10 us: %d (short: %d)" % (so["triggers"], so["short_triggers"]))
check(so["readings_ok"] >= sim_s * 10, "Ok sonar readings: %d" % so["readings_ok"])
check(so["readings_in_range"] == so["readings_ok"], "all Ok readings in 20..4000 mm (%d..%d mm)" % (so["min_range_mm"], so["max_range_mm"]))
ok, m = so["readings_ok"], so["readings_matching_injected"]
check(ok > 0 and m >= 0.8 * ok, "readings matching an injected echo: %d of %d" % (m, ok))
check(en["edges_driven"] > 100 and rep["distance_m"] > 0.05, "robot moved: %.2f m, %d encoder edges" % (rep["distance_m"], en["edges_driven"]))
for side in ("left", "right"):
    t, f = en["true_%s_counts" % side], en["firmware_%s_counts" % side]
    if board == "uno":
        # Single channel: the firmware signs each count by its model of the motor's lag on the
        # command (EncoderTracker); a count near a reversal can still take the wrong sign.
        n = en["true_%s_transitions" % side]
        check(abs(f - t) <= 0.3 * n + 50, "firmware %s encoder total %d follows the wheel (%d, %d transitions)" % (side, f, t, n))
    else:
        check(abs(f - t) <= 0.1 * abs(t) + 400, "firmware %s encoder total %d follows the wheel (%d)" % (side, f, t))
check(fw["boots"] == 1 and fw["watchdog_resets"] == 0 and fw["cpu_error"] == "", "one boot, no watchdog reset, CPU running (boots %d, resets %d %s)" % (fw["boots"], fw["watchdog_resets"], fw["cpu_error"]))
check(st["painted"] and st["high_water_bytes"] > 0, "stack painted, high-water %d B" % st["high_water_bytes"])
check(st["never_used_bytes"] >= 64 and st["static_ram_bytes"] + st["high_water_bytes"] < st["ram_bytes"],
      "stack high-water %d B + static %d B below %d B RAM (%d B never used)" % (st["high_water_bytes"], st["static_ram_bytes"], st["ram_bytes"], st["never_used_bytes"]))
check(fw["status_logs"] > 0 and fw["reported_min_free_stack_bytes"] >= st["never_used_bytes"],
      "firmware-reported free stack %d B >= harness-measured %d B" % (fw["reported_min_free_stack_bytes"], st["never_used_bytes"]))
print("avrsim mission: %.1f s simulated in %.1f s wall (%.2fx real time, %.1f MHz emulated), %d AVR cycles"
      % (rep["sim_time_s"], rep["wall_time_s"], rep["speedup"], rep["emulated_mhz"], rep["avr_cycles"]))
sys.exit(1 if fails else 0)
PY
