#!/usr/bin/env bash
# check_uno.sh AVRSIM_UNO BRIDGE UNO_BUILD_DIR WORLD_YAML OUT_DIR
# handymap-bridge --check on the Uno, end to end in emulation (handymap-avrsim-uno --pty), three
# boards at once in the lab arena with the HandyBoard robot:
#   - the check image (handymap-fw-check) on a good board: the swept sonar, both single-channel
#     wheels and the light and ground sensors PASS, exit 0;
#   - the check image with the sonar unplugged: sonar 0 FAILs naming the Uno's pins (ECHO on A3,
#     TRIG on D8), exit 7;
#   - the mapping image (handymap-fw, no room for the self-test): the check says which image to
#     flash, exit 8.
set -uo pipefail
avrsim=$1 bridge=$2 uno=$3 world=$4 out=$5
for f in handymap-fw-check.elf handymap-fw.elf; do
  if [ ! -f "$uno/mcu/app/$f" ]; then
    echo "check: FAIL firmware image $uno/mcu/app/$f not found (build the avr-uno preset first)"; exit 1
  fi
done
rm -rf "$out"; mkdir -p "$out"
. "$(dirname "$0")/check_lib.sh"
run_board good "$uno/mcu/app/handymap-fw-check.elf" "" &
run_board unplugged "$uno/mcu/app/handymap-fw-check.elf" "sonar0-unplugged" &
run_board mapping "$uno/mcu/app/handymap-fw.elf" "" &
wait
expect_rc good 0
expect good "^board check: 'uno' \(1 sonar\)" "the Uno's Hello"
expect good "^6 items: 6 PASS, 0 FAIL, 0 SKIP" "6 PASS"
expect good "^left wheel +PASS .*single-channel encoder" "left wheel PASS (single channel)"
expect good "^ground sensor +PASS" "ground sensor PASS"
expect_rc unplugged 7
expect unplugged "^sonar 0 +FAIL .*no echo in [0-9]+ pings: check ECHO on A3 and TRIG on D8" "sonar 0 unplugged: ECHO on A3, TRIG on D8"
expect unplugged "^right wheel +PASS" "the wheels still PASS"
expect_rc mapping 8
expect mapping "this image has none .*--target flash-check" "the mapping image: flash the check image"
report_on_failure good unplugged mapping
exit $fail
