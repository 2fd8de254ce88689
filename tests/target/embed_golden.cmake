# hm_embed_golden_trace(OUT_CPP): adds the build step that writes tests/golden/grid_trace.bin as
# OUT_CPP (kGoldenTrace[] / kGoldenTraceLen) with mcu/bench's embed.cmake, the generator of the
# AVR benchmark's copy. Used by the host build (tests.cmake) and the cross images
# (CMakeLists.txt). Off the AVR, add tests/target/pgmspace to the include path: the generated
# file includes <avr/pgmspace.h>.
function(hm_embed_golden_trace out_cpp)
  get_filename_component(_root "${CMAKE_CURRENT_FUNCTION_LIST_DIR}/../.." ABSOLUTE)
  set(_trace ${_root}/tests/golden/grid_trace.bin)
  set(_embed ${_root}/mcu/bench/embed.cmake)
  add_custom_command(OUTPUT ${out_cpp}
    COMMAND ${CMAKE_COMMAND} -DIN=${_trace} -DOUT=${out_cpp} -P ${_embed}
    DEPENDS ${_trace} ${_embed} VERBATIM)
endfunction()
