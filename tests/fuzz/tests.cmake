# tests/fuzz: libFuzzer target for the wire protocol (issue 8), built with Debian's clang because
# g++ has no libFuzzer. CTest `fuzz_frame_build` compiles it (fixture), `fuzz_frame` runs it for a
# bounded time on the committed seed corpus; new inputs go to the build folder, never the source.
find_program(HM_CLANGXX NAMES clang++ clang++-16 clang++-15 clang++-14)
if(NOT HM_CLANGXX)
  message(STATUS "clang++ not found: fuzz tests not registered")
  return()
endif()

set(HM_FUZZ_SECONDS 20 CACHE STRING "Run time of each fuzz test in seconds")
set(_fuzz_dir ${CMAKE_BINARY_DIR}/fuzz)
file(MAKE_DIRECTORY ${_fuzz_dir}/corpus_frame)
file(GLOB _proto_src CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shared/src/*.cpp)
file(GLOB _proto_hdr CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shared/include/hm/proto/*.hpp)
add_custom_command(
  OUTPUT ${_fuzz_dir}/fuzz_frame
  COMMAND ${HM_CLANGXX} -std=c++17 -g -O1 -Wall -Wextra -Werror
          -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
          -I${CMAKE_SOURCE_DIR}/shared/include
          ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_frame.cpp ${_proto_src}
          -o ${_fuzz_dir}/fuzz_frame
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_frame.cpp ${_proto_src} ${_proto_hdr}
          ${CMAKE_SOURCE_DIR}/mcu/core/include/hm/core/status.hpp
  COMMENT "Building libFuzzer target fuzz_frame with ${HM_CLANGXX}"
  VERBATIM)
add_custom_target(hm_fuzz_frame DEPENDS ${_fuzz_dir}/fuzz_frame)

add_test(NAME fuzz_frame_build
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target hm_fuzz_frame)
set_tests_properties(fuzz_frame_build PROPERTIES FIXTURES_SETUP hm_fuzz_frame LABELS fuzz)
add_test(NAME fuzz_frame
         COMMAND ${_fuzz_dir}/fuzz_frame -max_total_time=${HM_FUZZ_SECONDS} -print_final_stats=1
                 -artifact_prefix=${_fuzz_dir}/ ${_fuzz_dir}/corpus_frame
                 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/frame)
set_tests_properties(fuzz_frame PROPERTIES FIXTURES_REQUIRED hm_fuzz_frame LABELS fuzz
                     TIMEOUT 120)
