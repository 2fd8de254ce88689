#!/usr/bin/env bash
# reset.sh AVRSIM_EXE FIRMWARE_ELF WORLD_YAML OUT_DIR [SIM_S [RESET_AT_S]]
# The real firmware image on the emulated CPU, reset as by its watchdog at RESET_AT_S (simavr's
# avr_reset: I/O registers and peripherals, SRAM kept; MCUSR.WDRF set). Checks that the image keeps
# its strip queue across the reset the way the host build does (issue 16): the queue sits in
# .noinit, which the C runtime leaves alone, and its magic and checksum hold after the avr-gcc
# start-up code has run, so the new boot's Hello says its strip numbering continues:
#   - two boots, the second after a watchdog reset, which the firmware reports as its cause (0x08;
#     its Boot event once read MCUSR after the port's .init3 code had cleared it, and said 0);
#   - the bridge saw one board reset and one boot that continued its strips, none that restarted;
#   - no strip number is missing and strips were applied after the reset as well.
# A missing ELF fails with a message (build the avr-mega2560 preset first: tools/test.sh does).
set -euo pipefail
exe=$1 elf=$2 world=$3 out=$4 sim_s=${5:-20} reset_s=${6:-10}
if [ ! -f "$elf" ]; then
  echo "avrsim reset: FAIL firmware image $elf not found; build it first:" >&2
  echo "  cmake --preset avr-mega2560 && cmake --build --preset avr-mega2560  (or tools/test.sh)" >&2
  exit 1
fi
rm -rf "$out"
"$exe" --world "$world" --elf "$elf" --max-sim-s "$sim_s" --watchdog-reset-at "$reset_s" \
  --progress-s 0 --out "$out" > "$out.stdout" 2>&1 || {
  echo "avrsim reset: FAIL handymap-avrsim exited with $?" >&2; tail -20 "$out.stdout" >&2; exit 1; }
python3 - "$out/report.json" "$out.stdout" <<'PY'
import json, re, sys
rep = json.load(open(sys.argv[1]))
log = open(sys.argv[2]).read()
avr, link = rep["avr"]["firmware"], rep["link"]
causes = [int(c, 16) for c in re.findall(r"boot, reset cause flags 0x([0-9a-fA-F]+)", log)]
fail = []
def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok: fail.append(what)
check(avr["boots"] == 2, "two boots (%d)" % avr["boots"])
check(avr["watchdog_resets"] == 1, "one watchdog reset seen at .init1 (%d)" % avr["watchdog_resets"])
check(len(causes) >= 2 and causes[-1] & 0x08 != 0,
      "the second boot reports the watchdog as its cause (Boot events: %s)" % [hex(c) for c in causes])
check(link["board_resets"] == 1, "the bridge saw one board reset (%d)" % link["board_resets"])
check(link["boots_continuing_strips"] == 1 and link["boots_restarting_strips"] == 0,
      "the new boot kept its strip queue (continuing %d, restarting %d)"
      % (link["boots_continuing_strips"], link["boots_restarting_strips"]))
check(link["strips_missing"] == 0, "no strip number missing (%d)" % link["strips_missing"])
check(link["strips_applied"] > 0, "strips applied (%d)" % link["strips_applied"])
sys.exit(1 if fail else 0)
PY
