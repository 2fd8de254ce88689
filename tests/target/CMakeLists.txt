# The trace-replay image for one cross target, built by tests/target/tests.cmake through
# ExternalProject (never configured directly by the top-level project):
#   -DHM_TARGET_ARCH=arm  with cmake/toolchains/arm-none-eabi.cmake -> Cortex-M3 image for qemu
#   -DHM_TARGET_ARCH=avr  with cmake/toolchains/avr-gcc.cmake       -> ATmega2560 image for simavr
# Both compile, with the firmware flags, the core sources the replay stages exercise (listed in
# HM_TRACE_CORE_SOURCES: add a file there when a stage starts using it), trace_replay.cpp and the
# target's startup/output file. Cross-compiling the whole core is the AVR presets' job.
# The golden grid trace is compiled in by hm_embed_golden_trace (embed_golden.cmake).
cmake_minimum_required(VERSION 3.25)
project(HmTargetImage LANGUAGES C CXX)

set(HM_TARGET_ARCH "" CACHE STRING "arm | avr")
get_filename_component(HM_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
list(APPEND CMAKE_MODULE_PATH "${HM_ROOT}/cmake")
include(HmFirmwareFlags)
include(${CMAKE_CURRENT_SOURCE_DIR}/embed_golden.cmake)

set(HM_TRACE_CORE_SOURCES
  ${HM_ROOT}/mcu/core/src/fixed.cpp
  ${HM_ROOT}/mcu/core/src/grid.cpp
  ${HM_ROOT}/mcu/core/src/sonar_ray.cpp
  ${HM_ROOT}/mcu/core/src/vfh.cpp
  ${HM_ROOT}/mcu/core/src/grid_trace.cpp
  ${HM_ROOT}/mcu/core/src/encoder.cpp
  ${HM_ROOT}/mcu/core/src/kinematics.cpp)
set(HM_GOLDEN_CPP ${CMAKE_CURRENT_BINARY_DIR}/golden_trace_data.cpp)
hm_embed_golden_trace(${HM_GOLDEN_CPP})

if(HM_TARGET_ARCH STREQUAL "arm")
  set(HM_TARGET_SOURCES arm/arm_main.cpp)
  set(HM_TARGET_LINK -T${CMAKE_CURRENT_SOURCE_DIR}/arm/lm3s6965.ld -nostartfiles)
  set(HM_TARGET_INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/pgmspace)  # PROGMEM for the generated file
elseif(HM_TARGET_ARCH STREQUAL "avr")
  add_compile_options(-mmcu=atmega2560 -DF_CPU=16000000UL)
  add_link_options(-mmcu=atmega2560 -Wl,--gc-sections)
  set(HM_TARGET_SOURCES avr/avr_main.cpp)
  set(HM_TARGET_LINK)
  set(HM_TARGET_INCLUDES)
else()
  message(FATAL_ERROR "HM_TARGET_ARCH must be arm or avr")
endif()
add_compile_options(-Os -ffunction-sections -fdata-sections)

add_executable(hm_trace_replay trace_replay.cpp ${HM_TARGET_SOURCES} ${HM_TRACE_CORE_SOURCES}
  ${HM_GOLDEN_CPP})
target_include_directories(hm_trace_replay PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR} ${HM_TARGET_INCLUDES}
  ${HM_ROOT}/mcu/core/include ${HM_ROOT}/mcu/hal/include ${HM_ROOT}/shared/include
  ${HM_ROOT}/mcu/boards/mega2560)
target_link_options(hm_trace_replay PRIVATE ${HM_TARGET_LINK} -Wl,-Map=hm_trace_replay.map)
set_target_properties(hm_trace_replay PROPERTIES SUFFIX ".elf")
hm_firmware_target(hm_trace_replay)

if(HM_TARGET_ARCH STREQUAL "avr")
  # Cycle counts of the fixed-point functions, read from Timer1 in simavr (tests/target/README.md).
  add_executable(hm_fixed_cycles avr/fixed_cycles.cpp ${HM_ROOT}/mcu/core/src/fixed.cpp)
  target_include_directories(hm_fixed_cycles PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR} ${HM_ROOT}/mcu/core/include ${HM_ROOT}/mcu/boards/mega2560)
  set_target_properties(hm_fixed_cycles PROPERTIES SUFFIX ".elf")
  hm_firmware_target(hm_fixed_cycles)
endif()
