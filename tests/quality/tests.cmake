# tests/quality: the mapping-quality gate (issue 14). tools/quality explores a small subset of the
# world suite with the noise-free and the thesis robot and fails when a run falls below
# tools/quality-gate.json's "gate" thresholds (its "target" verdict is printed, not enforced).
# The runs need an optimised simulator (a Debug one is several times slower). About 30 s of runs
# on 2 cores.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(NOT Python3_Interpreter_FOUND)
  message(STATUS "python3 not found: quality gate not registered")
  return()
endif()
# In an optimised tree (the test command's host pass, host-release) the gate runs this tree's own
# handymap-sim; in a Debug tree the fixture quality.release_build builds the host-release one
# first (a no-op when it is up to date).
if(CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$")
  set(_hm_quality_bin $<TARGET_FILE:handymap-sim>)
else()
  set(_hm_quality_bin ${CMAKE_SOURCE_DIR}/build/host-release/bin/handymap-sim)
  add_test(NAME quality.release_build
           COMMAND sh -c "${CMAKE_COMMAND} --preset host-release >/dev/null && ${CMAKE_COMMAND} --build --preset host-release --target handymap-sim"
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(quality.release_build PROPERTIES FIXTURES_SETUP hm_quality_bin
                       LABELS "quality;no-asan" TIMEOUT 1200)
endif()
add_test(NAME quality.gate
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/quality
                 --bin ${_hm_quality_bin}
                 --gate ${CMAKE_SOURCE_DIR}/tools/quality-gate.json
                 --worlds thesis_room lab_arena round_room --robots thesis_ideal thesis --seeds 1
                 --max-sim-s 600 --jobs 2 --json ${CMAKE_BINARY_DIR}/test-tmp/quality.json)
set_tests_properties(quality.gate PROPERTIES LABELS "quality;no-asan" TIMEOUT 300)
if(TEST quality.release_build)
  set_tests_properties(quality.gate PROPERTIES FIXTURES_REQUIRED hm_quality_bin)
endif()
