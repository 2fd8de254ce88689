#!/usr/bin/env bash
# avr-size-check.sh ELF MCU RAM_BYTES STACK_RESERVE_BYTES [FLASH_BYTES]
# Prints flash and static RAM of an AVR ELF (avr-size -C) and fails (exit 1) when
#  - static RAM (.data + .bss + .noinit) leaves fewer than STACK_RESERVE_BYTES of RAM_BYTES free;
#  - the image (.text + .data) is larger than FLASH_BYTES, the flash the board's bootloader leaves
#    to the application (the linker only knows the whole chip's);
#  - the ELF contains the heap (malloc, free, operator new/delete);
#  - the ELF contains soft-float routines (the firmware is integer-only);
#  - a variable the firmware keeps across a watchdog reset (g_last_assert_id, g_strips: the strips
#    not yet acked) is not in .noinit, where the C runtime would leave it alone at start-up.
set -euo pipefail
elf=$1 mcu=$2 ram=$3 reserve=$4 flash=${5:-0}
size_out=$(avr-size -C --mcu="$mcu" "$elf")
echo "$size_out" | sed 's/^/  /'
data=$(echo "$size_out" | awk '/^Data:/ {print $2}')
prog=$(echo "$size_out" | awk '/^Program:/ {print $2}')
if [ -z "$data" ] || [ -z "$prog" ]; then
  echo "avr-size-check: cannot read the Program / Data sizes of $elf" >&2; exit 1
fi
free=$((ram - data))
flash_of=""
[ "$flash" -gt 0 ] && flash_of=" of ${flash} B"
echo "avr-size-check: $(basename "$elf") [$mcu] flash ${prog} B${flash_of}, static RAM ${data} B of ${ram} B, ${free} B left for the stack (reserve ${reserve} B)"
fail=0
if [ "$free" -lt "$reserve" ]; then
  echo "avr-size-check: FAIL static RAM leaves ${free} B < stack reserve ${reserve} B" >&2; fail=1
fi
if [ "$flash" -gt 0 ] && [ "$prog" -gt "$flash" ]; then
  echo "avr-size-check: FAIL image ${prog} B > ${flash} B of application flash (bootloader excluded)" >&2
  fail=1
fi
syms=$(avr-nm -C "$elf" | awk '{print $NF}')
heap=$(echo "$syms" | grep -E '^(malloc|free|calloc|realloc|operator new.*|operator delete.*|__brkval)$' || true)
if [ -n "$heap" ]; then echo "avr-size-check: FAIL heap symbols in ELF: $(echo $heap)" >&2; fail=1; fi
flt=$(echo "$syms" | grep -E '^__(addsf3|subsf3|mulsf3|divsf3|fixsfsi|fixunssfsi|floatsisf|floatunsisf|adddf3|muldf3)$' || true)
if [ -n "$flt" ]; then echo "avr-size-check: FAIL soft-float in ELF: $(echo $flt)" >&2; fail=1; fi
misplaced=$(avr-objdump -t "$elf" | grep -E ' O .*(g_last_assert_id|g_strips)' |
            grep -v ' O \.noinit' | awk '{print $NF}' || true)
if [ -n "$misplaced" ]; then
  echo "avr-size-check: FAIL not in .noinit (a reset would clear them): $(echo $misplaced)" >&2
  fail=1
fi
exit $fail
