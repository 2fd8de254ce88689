# host_sim/avr: the AVR firmware image on Debian's libsimavr in the simulated world.
#   hm_avrsim        the harness library (AvrMission, ElfSymbols)
#   handymap-avrsim  CLI (CLI11): --elf plus handymap-sim's run options (hm/sim/run_options.hpp)
# Needs hm_sim (runner peers, outputs) and libsimavr; skipped with a message when either is absent.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(HM_SIMAVR QUIET IMPORTED_TARGET simavr)
endif()
if(NOT TARGET hm_sim OR NOT HM_SIMAVR_FOUND)
  message(STATUS "host_sim/avr: hm_sim or libsimavr missing, handymap-avrsim not built")
  return()
endif()
find_package(CLI11 CONFIG REQUIRED)
add_library(hm_avrsim STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/avr/avr_mission.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/avr/avr_observe.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/avr/elf_symbols.cpp)
target_include_directories(hm_avrsim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/avr/include)
target_link_libraries(hm_avrsim PUBLIC hm_sim PkgConfig::HM_SIMAVR)
hm_host_target(hm_avrsim)

add_executable(handymap-avrsim ${CMAKE_CURRENT_SOURCE_DIR}/avr/main.cpp)
target_link_libraries(handymap-avrsim PRIVATE hm_avrsim CLI11::CLI11)
hm_host_target(handymap-avrsim)

# The Uno's image (avr-uno preset) on the emulated ATmega328P: the same harness built against the
# Uno's firmware configuration (hm_sim_uno: robot checks, drive geometry), the Uno's pin map.
if(TARGET hm_sim_uno)
  add_library(hm_avrsim_uno STATIC
    ${CMAKE_CURRENT_SOURCE_DIR}/avr/avr_mission.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/avr/avr_observe.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/avr/elf_symbols.cpp)
  target_include_directories(hm_avrsim_uno PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/avr/include)
  target_link_libraries(hm_avrsim_uno PUBLIC hm_sim_uno PkgConfig::HM_SIMAVR)
  hm_host_target(hm_avrsim_uno)
  add_executable(handymap-avrsim-uno ${CMAKE_CURRENT_SOURCE_DIR}/avr/main.cpp)
  target_link_libraries(handymap-avrsim-uno PRIVATE hm_avrsim_uno CLI11::CLI11)
  target_compile_definitions(handymap-avrsim-uno PRIVATE HM_AVRSIM_UNO=1)
  hm_host_target(handymap-avrsim-uno)
endif()
