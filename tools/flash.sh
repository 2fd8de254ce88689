#!/usr/bin/env bash
# Flashes a HandyMap firmware image onto an Arduino board over its USB serial port with avrdude
# (Debian package avrdude; tools/install-deps.sh installs it). The build's `flash` target calls it
# with the board's settings (cmake/boards/*.cmake):
#   cmake --build --preset avr-mega2560 --target flash      # port from HM_PORT or -DHM_PORT=...
#
#   tools/flash.sh --hex FILE --part PART --programmer PROG --baud BAUD [--port PORT] [--dry-run]
# PORT defaults to $HM_PORT. --dry-run (or HM_FLASH_DRY_RUN=1, for the build target) prints the
# avrdude command line and exits 0.
# Exit status: 0 flashed (or dry run), 2 usage error, no port given or no such port, avrdude or
# the image missing,
# 3 avrdude failed (its own message is printed, followed by a hint).
set -uo pipefail

die() { echo "flash: $*" >&2; exit 2; }

hex="" part="" prog="" baud="" port="${HM_PORT:-}" dry="${HM_FLASH_DRY_RUN:-0}"
while [ $# -gt 0 ]; do
  case "$1" in
    --hex) hex="${2:-}"; shift 2 ;;
    --part) part="${2:-}"; shift 2 ;;
    --programmer) prog="${2:-}"; shift 2 ;;
    --baud) baud="${2:-}"; shift 2 ;;
    --port) port="${2:-}"; shift 2 ;;
    --dry-run) dry=1; shift ;;
    *) die "unknown argument '$1' (usage: tools/flash.sh --hex FILE --part PART --programmer PROG --baud BAUD [--port PORT] [--dry-run])" ;;
  esac
done
[ -n "$hex" ] && [ -n "$part" ] && [ -n "$prog" ] && [ -n "$baud" ] ||
  die "--hex, --part, --programmer and --baud are required"
[ -n "$port" ] ||
  die "no serial port: set HM_PORT (HM_PORT=/dev/ttyACM0 cmake --build --preset avr-mega2560 --target flash) or configure with -DHM_PORT=/dev/ttyACM0; 'handymap-bridge --list-ports' lists the candidates"
[ -f "$hex" ] || die "no firmware image $hex: build the preset first"

cmd=(avrdude -p "$part" -c "$prog" -P "$port" -b "$baud" -D -U "flash:w:$hex:i")
if [ "$dry" -eq 1 ]; then
  printf '%s\n' "${cmd[*]}"
  exit 0
fi
command -v avrdude >/dev/null 2>&1 ||
  die "avrdude not found: install it with tools/install-deps.sh (Debian package avrdude)"
# A port that does not exist is refused here: avrdude 7.1's stk500v2 ("wiring") programmer
# retries such a port without end instead of failing.
[ -e "$port" ] ||
  die "serial port $port does not exist: is the board plugged in? 'handymap-bridge --list-ports' lists the candidates"

echo "flash: ${cmd[*]}"
if ! "${cmd[@]}"; then
  echo "flash: avrdude failed on $port. Check that the board is plugged in and powered, that" \
       "$port is its port ('handymap-bridge --list-ports'), that no other program (a running" \
       "bridge, a serial monitor) holds it, and that the board is a $part with the Arduino" \
       "bootloader ($prog protocol, $baud baud)." >&2
  exit 3
fi
echo "flash: done"
