# mcu/bench: cycle benchmark of the mapping core for simavr (tools/avr-cycles runs it).
# Built only for the ATmega2560 (the figures of issue 3 are for that MCU at 16 MHz).
if(NOT HM_BOARD STREQUAL "mega2560")
  return()
endif()
# Embed the golden trace so the image replays it and reports the hash (host == target check).
set(_trace ${CMAKE_SOURCE_DIR}/tests/golden/grid_trace.bin)
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/golden_trace_data.cpp)
add_custom_command(OUTPUT ${_gen}
  COMMAND ${CMAKE_COMMAND} -DIN=${_trace} -DOUT=${_gen} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${_trace} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake VERBATIM)
add_executable(hm-grid-bench ${CMAKE_CURRENT_SOURCE_DIR}/bench_main.cpp ${_gen})
target_link_libraries(hm-grid-bench PRIVATE hm_core hm_proto hm_port_avr)
set_target_properties(hm-grid-bench PROPERTIES SUFFIX ".elf")
hm_firmware_target(hm-grid-bench)
hm_avr_firmware(hm-grid-bench)
