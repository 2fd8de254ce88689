# tests/fuzz: libFuzzer targets (issue 8), built with Debian's clang because g++ has no libFuzzer.
# The library sources they test are compiled again by clang with the sanitizers (never the g++
# static libraries). For each target NAME, CTest `fuzz_NAME_build` compiles it (fixture) and
# `fuzz_NAME` runs it for HM_FUZZ_SECONDS on the committed seed corpus tests/fuzz/corpus/NAME;
# new inputs go to the build folder, never the source. Targets:
#   frame  the stream decoder and every message decoder (shared/)
#   world  load_world: map_server YAML + PGM/PPM/PNG/BMP (host_sim/world/)
#   robot  load_robot_config (host_sim/world/)
find_program(HM_CLANGXX NAMES clang++ clang++-16 clang++-15 clang++-14)
if(NOT HM_CLANGXX)
  message(STATUS "clang++ not found: fuzz tests not registered")
  return()
endif()

set(HM_FUZZ_SECONDS 15 CACHE STRING "Run time of each fuzz test in seconds")
set(_fuzz_dir ${CMAKE_BINARY_DIR}/fuzz)
set(_fuzz_flags -std=c++17 -g -O1 -Wall -Wextra -Werror
                -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)

# hm_fuzz_target(NAME SOURCES files... DEPENDS files... ARGS compile/link args...)
function(hm_fuzz_target name)
  cmake_parse_arguments(F "" "" "SOURCES;DEPENDS;ARGS" ${ARGN})
  file(MAKE_DIRECTORY ${_fuzz_dir}/corpus_${name})
  add_custom_command(
    OUTPUT ${_fuzz_dir}/fuzz_${name}
    COMMAND ${HM_CLANGXX} ${_fuzz_flags} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_${name}.cpp
            ${F_SOURCES} ${F_ARGS} -o ${_fuzz_dir}/fuzz_${name}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_${name}.cpp ${F_SOURCES} ${F_DEPENDS}
    COMMENT "Building libFuzzer target fuzz_${name} with ${HM_CLANGXX}"
    VERBATIM)
  add_custom_target(hm_fuzz_${name} DEPENDS ${_fuzz_dir}/fuzz_${name})
  add_test(NAME fuzz_${name}_build
           COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target hm_fuzz_${name})
  set_tests_properties(fuzz_${name}_build PROPERTIES FIXTURES_SETUP hm_fuzz_${name} LABELS fuzz)
  # -malloc_limit_mb: a loader must refuse absurd header sizes before allocating for them.
  add_test(NAME fuzz_${name}
           COMMAND ${_fuzz_dir}/fuzz_${name} -max_total_time=${HM_FUZZ_SECONDS}
                   -print_final_stats=1 -malloc_limit_mb=1024 -timeout=10
                   -artifact_prefix=${_fuzz_dir}/${name}- ${_fuzz_dir}/corpus_${name}
                   ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${name})
  set_tests_properties(fuzz_${name} PROPERTIES FIXTURES_REQUIRED hm_fuzz_${name} LABELS fuzz
                       TIMEOUT 120)
endfunction()

file(GLOB _proto_src CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shared/src/*.cpp)
file(GLOB _proto_hdr CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shared/include/hm/proto/*.hpp)
hm_fuzz_target(frame SOURCES ${_proto_src}
               DEPENDS ${_proto_hdr} ${CMAKE_SOURCE_DIR}/shared/include/hm/status.hpp
               ARGS -I${CMAKE_SOURCE_DIR}/shared/include)

if(TARGET hm_sim_world)
  file(GLOB _world_src CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host_sim/world/*.cpp
       ${CMAKE_SOURCE_DIR}/bridge/src/geometry/*.cpp)
  file(GLOB _world_hdr CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host_sim/world/include/hm/sim/*.hpp
       ${CMAKE_SOURCE_DIR}/bridge/include/hm/bridge/geometry/*.hpp)
  set(_world_args -I${CMAKE_SOURCE_DIR}/host_sim/world/include -I${CMAKE_SOURCE_DIR}/bridge/include
                  -DHM_SIM_ROBOTS_DIR="${CMAKE_SOURCE_DIR}/host_sim/robots"
                  -DHM_SIM_WORLDS_DIR="${CMAKE_SOURCE_DIR}/host_sim/worlds"
                  -DHM_SIM_SHARED_WORLDS_DIR="${CMAKE_SOURCE_DIR}/../shared/worlds" -lyaml-cpp -lpng)
  hm_fuzz_target(world SOURCES ${_world_src} DEPENDS ${_world_hdr} ARGS ${_world_args})
  hm_fuzz_target(robot SOURCES ${_world_src} DEPENDS ${_world_hdr} ARGS ${_world_args})
endif()
