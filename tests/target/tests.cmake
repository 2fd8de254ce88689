# tests/target: cross-target determinism (see README.md in this folder). Included by
# tests/CMakeLists.txt in host builds.
#   hm_trace_replay_host          the replay on x86-64 (firmware flags, linked with hm_core)
#   hm_target_image_{arm,avr}     the replay for Cortex-M3 and ATmega2560, each an ExternalProject
#                                 of this folder's CMakeLists.txt with its toolchain file. Not in
#                                 ALL: the CTest fixture target_images builds them, so a core file
#                                 that does not cross-compile fails the tests, not the host build.
#   CTest target_determinism      the three runs must print identical HM-TRACE lines, and the
#                                 golden grid trace's hash must equal tests/golden/grid_trace.hash
#   CTest target_avr_fixed_cycles cycle counts of the fixed-point functions in simavr
include(ExternalProject)
set(_hm_tt ${CMAKE_CURRENT_LIST_DIR})
include(${_hm_tt}/embed_golden.cmake)

# The grid stages replay tests/golden/grid_trace.bin, compiled in (hm_embed_golden_trace).
set(_hm_golden_cpp ${CMAKE_CURRENT_BINARY_DIR}/target/golden_trace_data.cpp)
hm_embed_golden_trace(${_hm_golden_cpp})
add_library(hm_trace_replay_fw OBJECT ${_hm_tt}/trace_replay.cpp ${_hm_golden_cpp})
target_include_directories(hm_trace_replay_fw PRIVATE ${_hm_tt}/pgmspace)
target_link_libraries(hm_trace_replay_fw PRIVATE hm_core)
hm_firmware_target(hm_trace_replay_fw)
add_executable(hm_trace_replay_host ${_hm_tt}/host_main.cpp $<TARGET_OBJECTS:hm_trace_replay_fw>)
target_include_directories(hm_trace_replay_host PRIVATE ${_hm_tt})
target_link_libraries(hm_trace_replay_host PRIVATE hm_core hm_host_hal)
hm_host_target(hm_trace_replay_host)

set(_hm_images)
foreach(arch arm avr)
  if(arch STREQUAL "arm")
    set(_tc ${CMAKE_SOURCE_DIR}/cmake/toolchains/arm-none-eabi.cmake)
  else()
    set(_tc ${CMAKE_SOURCE_DIR}/cmake/toolchains/avr-gcc.cmake)
  endif()
  ExternalProject_Add(hm_target_image_${arch}
    SOURCE_DIR ${_hm_tt}
    BINARY_DIR ${CMAKE_BINARY_DIR}/target-${arch}
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${_tc} -DHM_TARGET_ARCH=${arch}
    BUILD_COMMAND ${CMAKE_COMMAND} --build <BINARY_DIR> -j1
    BUILD_ALWAYS TRUE
    INSTALL_COMMAND ""
    EXCLUDE_FROM_ALL TRUE
    BUILD_BYPRODUCTS ${CMAKE_BINARY_DIR}/target-${arch}/hm_trace_replay.elf)
  list(APPEND _hm_images hm_target_image_${arch})
endforeach()
add_custom_target(hm_target_images DEPENDS ${_hm_images})

add_test(NAME target_images
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target hm_target_images)
set_tests_properties(target_images PROPERTIES FIXTURES_SETUP hm_target_images LABELS target
                     TIMEOUT 300)

add_test(NAME target_determinism
         COMMAND bash ${_hm_tt}/determinism.sh $<TARGET_FILE:hm_trace_replay_host>
                 ${CMAKE_BINARY_DIR}/target-arm/hm_trace_replay.elf
                 ${CMAKE_BINARY_DIR}/target-avr/hm_trace_replay.elf
                 ${CMAKE_SOURCE_DIR}/tests/golden/grid_trace.hash)
set_tests_properties(target_determinism PROPERTIES FIXTURES_REQUIRED hm_target_images
                     LABELS target TIMEOUT 90)

add_test(NAME target_avr_fixed_cycles
         COMMAND bash ${_hm_tt}/simavr-run.sh ${CMAKE_BINARY_DIR}/target-avr/hm_fixed_cycles.elf)
set_tests_properties(target_avr_fixed_cycles PROPERTIES FIXTURES_REQUIRED hm_target_images
                     LABELS target TIMEOUT 60 PASS_REGULAR_EXPRESSION "HM-CYCLES end"
                     FAIL_REGULAR_EXPRESSION "HM-CYCLES assert")
