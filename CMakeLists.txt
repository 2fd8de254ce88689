# HandyMap: sonar mapping for robots on cheap microcontrollers.
# One source tree, several builds chosen by CMakePresets.json:
#   host / host-asan   : firmware core + shared protocol natively, host_sim, bridge, tools, tests
#   avr-mega2560 / avr-uno : the firmware for the real board (avr-gcc 5.4, gnu++14, no C++ library)
cmake_minimum_required(VERSION 3.25)
project(HandyMap VERSION 0.1.0 LANGUAGES C CXX)

set(HM_BOARD "host" CACHE STRING "Target board: host | mega2560 | uno")
set_property(CACHE HM_BOARD PROPERTY STRINGS host mega2560 uno)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(HmFirmwareFlags)

if(HM_BOARD STREQUAL "host")
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  option(HM_SANITIZE "Build host code with ASan and UBSan" OFF)
  include(HmHostFlags)
else()
  include(boards/${HM_BOARD})
endif()

add_subdirectory(shared)
add_subdirectory(mcu)

if(HM_BOARD STREQUAL "host")
  enable_testing()
  add_subdirectory(host_sim)
  add_subdirectory(bridge)
  add_subdirectory(tools)
  add_subdirectory(tests)
endif()
