#!/usr/bin/env bash
# wiring.guide: the committed wiring guides are what tools/wiring-guide makes of the pin maps, and
# the tool follows the macros of pins.hpp and refuses a pin map that contradicts itself.
# Usage: wiring_check.sh SOURCE_DIR
set -u
src="$1"
tool="$src/tools/wiring-guide"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() {  # check NAME CONDITION-EXIT-STATUS
  if [ "$2" = 0 ]; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi
}

# 1. The committed guides are up to date with both pin maps.
python3 "$tool" --check >"$tmp/check.out" 2>&1
check "docs/wiring matches mcu/boards/*/pins.hpp" $?
cat "$tmp/check.out"

# 2. The guide follows the macros: move the left encoder's B channel to PD7 (header D38) in the
#    macro and in the comment table, and the generated table says D38 with PD7.
mkdir -p "$tmp/moved"
cp "$src/mcu/boards/mega2560/hm_board_config.hpp" "$tmp/moved/"
sed -e 's/^#define HM_PIN_ENC_LB 1$/#define HM_PIN_ENC_LB 7/' \
    -e 's#| PD0 / PD1    | D21 / D20  #| PD0 / PD7    | D21 / D38  #' \
    "$src/mcu/boards/mega2560/pins.hpp" >"$tmp/moved/pins.hpp"
grep -q "HM_PIN_ENC_LB 7" "$tmp/moved/pins.hpp" && grep -q "D21 / D38" "$tmp/moved/pins.hpp"
check "test set-up: the moved pin map was written" $?
python3 "$tool" --board mega2560 --pins "$tmp/moved/pins.hpp" --out "$tmp/moved" >"$tmp/moved.out" 2>&1
check "a consistent moved pin map generates" $?
grep -q "^| D38 | PD7 | wheel encoders | OUT B | encoder left B |$" "$tmp/moved/mega2560.md"
check "the guide shows the moved pin (D38, PD7)" $?
! grep -q "| D20 | PD1 |" "$tmp/moved/mega2560.md"
check "and no longer the old one (D20)" $?
grep -q "D38 (PD7)" "$tmp/moved/mega2560.svg"
check "the picture shows it too" $?

# 3. A macro moved without its comment row: refused, naming the row and both pin lists.
mkdir -p "$tmp/stale"
sed -e 's/^#define HM_PIN_ENC_LB 1$/#define HM_PIN_ENC_LB 7/' \
    "$src/mcu/boards/mega2560/pins.hpp" >"$tmp/stale/pins.hpp"
python3 "$tool" --board mega2560 --pins "$tmp/stale/pins.hpp" --out "$tmp/stale" >"$tmp/stale.out" 2>&1
rc=$?
[ "$rc" = 1 ]
check "a pin map whose table disagrees with its macros fails (exit $rc)" $?
grep -q "encoder left/ says D21, D20, the macros give D21, D38" "$tmp/stale.out"
check "and says which row and what each side says" $?
cat "$tmp/stale.out"

# 4. Two functions on one pin: refused.
mkdir -p "$tmp/clash"
sed -e 's/^#define HM_PIN_ENC_LB 1$/#define HM_PIN_ENC_LB 0/' \
    "$src/mcu/boards/mega2560/pins.hpp" >"$tmp/clash/pins.hpp"
python3 "$tool" --board mega2560 --pins "$tmp/clash/pins.hpp" --out "$tmp/clash" >"$tmp/clash.out" 2>&1
[ $? = 1 ] && grep -q "encoder left A and encoder left B both on PD0" "$tmp/clash.out"
check "two functions on one pin fail, naming both" $?

# 5. A stale committed guide is caught by --check.
cp -r "$src/docs/wiring" "$tmp/guides"
sed -i 's/| D21 | PD0 |/| D99 | PD0 |/' "$tmp/guides/mega2560.md"
python3 "$tool" --check --out "$tmp/guides" >"$tmp/old.out" 2>&1
rc=$?
[ "$rc" = 1 ] && grep -q "mega2560.md is out of date" "$tmp/old.out"
check "--check finds an edited guide (exit $rc)" $?
exit $fail
