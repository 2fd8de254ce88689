# tests/quality: the mapping-quality gate (issue 14). tools/quality explores a small subset of the
# world suite with the noise-free and the thesis robot and fails when a run falls below
# tools/quality-gate.json's "gate" thresholds (its "target" verdict is printed, not enforced).
# The runs need the Release simulator (a Debug one is several times slower), so the fixture
# quality.release_build configures and builds handymap-sim in the host-release preset first (a
# no-op when it is up to date). About 30 s of runs on 2 cores, plus the build when it is stale.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(NOT Python3_Interpreter_FOUND)
  message(STATUS "python3 not found: quality gate not registered")
  return()
endif()
add_test(NAME quality.release_build
         COMMAND sh -c "${CMAKE_COMMAND} --preset host-release >/dev/null && ${CMAKE_COMMAND} --build --preset host-release --target handymap-sim"
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(quality.release_build PROPERTIES FIXTURES_SETUP hm_quality_bin
                     LABELS "quality;no-asan" TIMEOUT 1200)
add_test(NAME quality.gate
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/quality
                 --bin ${CMAKE_SOURCE_DIR}/build/host-release/bin/handymap-sim
                 --gate ${CMAKE_SOURCE_DIR}/tools/quality-gate.json
                 --worlds thesis_room lab_arena round_room --robots thesis_ideal thesis --seeds 1
                 --max-sim-s 600 --jobs 2 --json ${CMAKE_BINARY_DIR}/test-tmp/quality.json)
set_tests_properties(quality.gate PROPERTIES FIXTURES_REQUIRED hm_quality_bin
                     LABELS "quality;no-asan" TIMEOUT 300)
