# Strict warnings for all host code (bridge, host_sim, tools, tests), the sanitizer switch and the
# shared precompiled headers.
set(HM_HOST_WARNINGS -Wall -Wextra -Werror -Wshadow -Wundef -Wconversion -Wsign-conversion
                     -Wno-error=deprecated-declarations)
if(HM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Precompiled headers (build time only: issue 18). Every host translation unit parses about
# 200,000 lines of the standard library, nlohmann/json, Eigen and GoogleTest, which is most of its
# compile time; two OBJECT libraries precompile them once per build and every host target reuses
# one of them (hm_pch_tests adds GoogleTest for the test suites). The flags that decide whether a
# .gch is valid (language standard, optimisation, sanitizers, warnings) are the same for all host
# targets; GCC falls back to the header text, with a warning (-Winvalid-pch), if one is not.
# HM_PCH=OFF builds without them.
option(HM_PCH "Precompile the common host headers" ON)
set(HM_PCH_HEADERS <algorithm> <array> <chrono> <cmath> <cstddef> <cstdint> <cstdio> <cstdlib>
                   <cstring> <deque> <fstream> <functional> <limits> <map> <memory> <optional>
                   <random> <set> <sstream> <string> <utility> <vector> <nlohmann/json.hpp>
                   <Eigen/Core>)
if(HM_PCH)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(nlohmann_json REQUIRED)
  find_package(GTest REQUIRED)
  set(_hm_pch_src ${CMAKE_CURRENT_LIST_DIR}/hm_pch.cpp)
  add_library(hm_pch_host OBJECT ${_hm_pch_src})
  target_link_libraries(hm_pch_host PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
  target_compile_options(hm_pch_host PRIVATE ${HM_HOST_WARNINGS} -Winvalid-pch)
  target_precompile_headers(hm_pch_host PRIVATE ${HM_PCH_HEADERS})
  add_library(hm_pch_tests OBJECT ${_hm_pch_src})
  target_link_libraries(hm_pch_tests PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json GTest::gtest)
  target_compile_options(hm_pch_tests PRIVATE ${HM_HOST_WARNINGS} -Winvalid-pch)
  target_precompile_headers(hm_pch_tests PRIVATE ${HM_PCH_HEADERS} <gtest/gtest.h>)
endif()

# hm_host_target(tgt [TESTS] [NO_PCH]): strict warnings on one host target (third-party headers
# are SYSTEM) and the shared precompiled headers (TESTS: the set with GoogleTest; NO_PCH: none,
# for targets built with other optimisation flags such as the benchmarks).
function(hm_host_target tgt)
  cmake_parse_arguments(H "TESTS;NO_PCH" "" "" ${ARGN})
  target_compile_options(${tgt} PRIVATE ${HM_HOST_WARNINGS})
  if(HM_PCH AND NOT H_NO_PCH)
    target_compile_options(${tgt} PRIVATE -Winvalid-pch)
    if(H_TESTS)
      target_precompile_headers(${tgt} REUSE_FROM hm_pch_tests)
    else()
      target_precompile_headers(${tgt} REUSE_FROM hm_pch_host)
    endif()
  endif()
endfunction()
