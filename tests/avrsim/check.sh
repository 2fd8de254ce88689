#!/usr/bin/env bash
# check.sh AVRSIM BRIDGE FIRMWARE_ELF WORLD_YAML OUT_DIR
# handymap-bridge --check end to end against the real firmware image on the emulated ATmega2560
# (handymap-avrsim --pty), twice at once in the same room:
#   - a good board: every sonar and both wheels PASS (the thesis robot has no light / ground
#     sensors: those SKIP), exit 0;
#   - a board with three wiring faults (--wiring-faults): sonar 3 unplugged, the left encoder's A
#     and B swapped, the right motor's leads swapped. Each must FAIL with the hint that names its
#     cause and pins (the two wheel faults look alike to the encoders: the sonars must tell them
#     apart), the other items PASS, exit 7.
set -uo pipefail
avrsim=$1 bridge=$2 elf=$3 world=$4 out=$5
if [ ! -f "$elf" ]; then
  echo "check: FAIL firmware image $elf not found (build the avr-mega2560 preset first)"; exit 1
fi
rm -rf "$out"; mkdir -p "$out"
. "$(dirname "$0")/check_lib.sh"
run_board good "$elf" "" &
run_board faulty "$elf" "sonar3-unplugged,left-encoder-reversed,right-motor-reversed" &
wait
expect_rc good 0
expect good "^13 items: 10 PASS, 0 FAIL, 3 SKIP" "10 PASS, 3 SKIP"
expect good "^left wheel +PASS .*turn clockwise" "left wheel PASS, the robot seen turning clockwise"
expect good "^right wheel +PASS .*turn counter-clockwise" "right wheel PASS, seen turning counter-clockwise"
expect_rc faulty 7
expect faulty "^sonar 3 +FAIL .*no echo in [0-9]+ pings: check ECHO on D50 and TRIG on D25" "sonar 3 unplugged: ECHO on D50"
expect faulty "^left wheel +FAIL .*ran forwards but its encoder counted backwards: swap encoder left A and B \(D21, D20\)" "left encoder reversed"
expect faulty "^right wheel +FAIL .*the motor is wired backwards: swap the right motor's two leads.*D31" "right motor reversed"
expect faulty "^13 items: 7 PASS, 3 FAIL, 3 SKIP" "7 PASS, 3 FAIL, 3 SKIP"
for s in 0 1 2 4 5 6 7; do expect faulty "^sonar $s +PASS" "sonar $s PASS"; done
report_on_failure good faulty
exit $fail
