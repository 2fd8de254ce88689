#!/usr/bin/env bash
# The avr presets' flash target without a board (issue 17): the avrdude command line it builds for
# each board, the errors without a port and on a port that does not exist, and avrdude's own
# failure on a path that is not a serial device (followed by our hint). Needs the AVR preset
# builds (tools/test.sh makes them first).
#   flash_check.sh MEGA_BUILD_DIR UNO_BUILD_DIR
set -uo pipefail
mega=$(cd "$1" && pwd) uno=$(cd "$2" && pwd)
fail=0
check() {  # check NAME EXPECTED_STATUS PATTERN OUTPUT STATUS
  if [ "$5" -ne "$2" ] || ! grep -qE -- "$3" <<<"$4"; then
    echo "FAIL $1: status $5 (want $2), output lacks /$3/:"; echo "$4"; fail=1
  else
    echo "ok   $1"
  fi
}
for b in "$mega m2560 wiring" "$uno m328p arduino"; do
  set -- $b
  [ -f "$1/build.ninja" ] || { echo "FAIL no AVR build in $1"; exit 1; }
  out=$(HM_FLASH_DRY_RUN=1 HM_PORT=/dev/ttyACM7 cmake --build "$1" --target flash 2>&1); st=$?
  check "$2 command line" 0 \
    "avrdude -p $2 -c $3 -P /dev/ttyACM7 -b 115200 -D -U flash:w:$1/mcu/app/handymap-fw.hex:i" "$out" $st
  out=$(env -u HM_PORT cmake --build "$1" --target flash 2>&1); st=$?
  check "$2 without a port" 1 "flash: no serial port: set HM_PORT" "$out" $st
  if command -v avrdude >/dev/null; then
    out=$(HM_PORT=/tmp/hm-no-such-port cmake --build "$1" --target flash 2>&1); st=$?
    check "$2 missing port" 1 "flash: serial port /tmp/hm-no-such-port does not exist" "$out" $st
    not_tty=$(mktemp)
    out=$(HM_PORT=$not_tty cmake --build "$1" --target flash 2>&1); st=$?
    rm -f "$not_tty"
    check "$2 not a serial port: avrdude's message" 1 "avrdude OS error: cannot set attributes for port $not_tty" "$out" $st
    check "$2 not a serial port: hint" 1 "flash: avrdude failed on $not_tty" "$out" $st
  else
    echo "FAIL avrdude not installed (tools/install-deps.sh installs it)"; fail=1
  fi
done
# The Uno's self-test image (handymap-bridge --check) has its own target.
out=$(HM_FLASH_DRY_RUN=1 HM_PORT=/dev/ttyACM7 cmake --build "$uno" --target flash-check 2>&1); st=$?
check "m328p check image command line" 0 \
  "avrdude -p m328p -c arduino -P /dev/ttyACM7 -b 115200 -D -U flash:w:$uno/mcu/app/handymap-fw-check.hex:i" "$out" $st
out=$(bash "$(dirname "$0")/../../tools/flash.sh" --bogus 2>&1); st=$?
check "unknown argument" 2 "flash: unknown argument '--bogus'" "$out" $st
exit $fail
