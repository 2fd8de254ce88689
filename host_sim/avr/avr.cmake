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
# hm_avrsim_variant(lib exe sim_lib): the harness library and its CLI against one firmware
# configuration (hm_sim: the host's Mega mirror; hm_sim_uno: the Uno's).
function(hm_avrsim_variant lib exe sim_lib)
  add_library(${lib} STATIC
    ${CMAKE_CURRENT_SOURCE_DIR}/avr/avr_mission.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/avr/avr_observe.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/avr/avr_pins.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/avr/elf_symbols.cpp)
  target_include_directories(${lib} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/avr/include)
  target_link_libraries(${lib} PUBLIC ${sim_lib} PkgConfig::HM_SIMAVR)
  hm_host_target(${lib})
  add_executable(${exe} ${CMAKE_CURRENT_SOURCE_DIR}/avr/main.cpp)
  target_link_libraries(${exe} PRIVATE ${lib} CLI11::CLI11)
  hm_host_target(${exe})
endfunction()

hm_avrsim_variant(hm_avrsim handymap-avrsim hm_sim)
# The Uno's image (avr-uno preset) on the emulated ATmega328P: the same harness built against the
# Uno's firmware configuration (hm_sim_uno: robot checks, drive geometry), the Uno's pin map.
if(TARGET hm_sim_uno)
  hm_avrsim_variant(hm_avrsim_uno handymap-avrsim-uno hm_sim_uno)
  target_compile_definitions(handymap-avrsim-uno PRIVATE HM_AVRSIM_UNO=1)
endif()
