# tests/faults: the soak (a 2-simulated-hour mission; hm_faults_tests covers the fault missions).
# About 1 min in a Release build and several times that in Debug, so the CTest exists only in
# Release trees (host-release preset; tools/soak builds and runs it). Labelled soak and no-asan.
if(TARGET hm_sim)
  add_executable(hm_faults_soak ${CMAKE_CURRENT_LIST_DIR}/soak/soak_main.cpp)
  target_link_libraries(hm_faults_soak PRIVATE hm_sim)
  target_compile_definitions(hm_faults_soak PRIVATE HM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  hm_host_target(hm_faults_soak)
  if(CMAKE_BUILD_TYPE STREQUAL "Release")
    add_test(NAME faults.soak COMMAND hm_faults_soak)
    set_tests_properties(faults.soak PROPERTIES LABELS "soak;no-asan" TIMEOUT 600)
  endif()
endif()
