# tests/grid: the ATmega2560 cycle benchmark of the mapping core, run in simavr (exact cycles).
# It needs the avr-mega2560 build (tools/test.sh builds it first); a missing ELF FAILS the test.
# Limits (issue 3): <= 25 cycles per cell over 80-cell rays at 360 angles (setup included), one
# 8-sonar sweep + one VFH evaluation < 32,000 cycles; and the golden-trace hash equals the host's.
if(TARGET avr-cycles)
  set(_hm_golden_hash "missing-run-tools/regen-golden.sh")
  if(EXISTS ${CMAKE_SOURCE_DIR}/tests/golden/grid_trace.hash)
    file(READ ${CMAKE_SOURCE_DIR}/tests/golden/grid_trace.hash _hm_golden_hash)
    string(STRIP "${_hm_golden_hash}" _hm_golden_hash)
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/golden/grid_trace.hash)
  add_test(NAME hm_grid_avr_bench
    COMMAND avr-cycles ${HM_AVR_MEGA_DIR}/mcu/bench/hm-grid-bench.elf
            --max-per-unit ray80=25
            --max-per-seg sweep8+vfh=32000
            --expect golden-hash=${_hm_golden_hash})
  # Not under ASan: libsimavr is not instrumented and keeps its allocations until exit.
  set_tests_properties(hm_grid_avr_bench PROPERTIES LABELS "grid;simavr;no-asan" TIMEOUT 120)
endif()
