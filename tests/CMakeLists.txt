# tests/: GoogleTest suites run by CTest. Each folder tests/<area>/ holding *_test.cpp files becomes
# one executable hm_<area>_tests linked against the libraries listed for that area below.
find_package(GTest REQUIRED)
include(GoogleTest)

# Where the AVR preset builds live (tests that run firmware images in simavr read ELFs from here;
# tools/test.sh builds the AVR presets before the host tests run).
set(HM_AVR_MEGA_DIR "${CMAKE_SOURCE_DIR}/build/avr-mega2560" CACHE PATH "avr-mega2560 build folder")
set(HM_AVR_UNO_DIR "${CMAKE_SOURCE_DIR}/build/avr-uno" CACHE PATH "avr-uno build folder")

# Test files whose file-local helpers share a name with another file's of the same suite.
set(HM_TEST_UNITY_APART
    bridge/mapping_planner_field_test.cpp fusion/ekf_jacobian_test.cpp fusion/ekf_update_test.cpp
    fusion/imu_source_test.cpp fusion/rl_bags_test.cpp live/live_stress_test.cpp
    sim/runner_lockstep_test.cpp sim/runner_session_test.cpp sim/sensors_test.cpp)
list(TRANSFORM HM_TEST_UNITY_APART PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
set_source_files_properties(${HM_TEST_UNITY_APART} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
set(HM_TEST_UNITY_BATCH 6 CACHE STRING "Test files compiled together (CMake unity batch size); 0 = all, 1 = none")

# hm_test_suite(area libs...): every *_test.cpp under tests/<area>/ into hm_<area>_tests.
function(hm_test_suite area)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*_test.cpp)
  if(NOT _srcs)
    return()
  endif()
  set(_libs)
  foreach(l ${ARGN})
    if(TARGET ${l})
      list(APPEND _libs ${l})
    endif()
  endforeach()
  set(name hm_${area}_tests)
  add_executable(${name} ${_srcs})
  target_link_libraries(${name} PRIVATE ${_libs} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    HM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    HM_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
    HM_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    HM_AVR_MEGA_DIR="${HM_AVR_MEGA_DIR}"
    HM_AVR_UNO_DIR="${HM_AVR_UNO_DIR}")
  hm_host_target(${name} TESTS)
  # Unity batches: the test files of one suite instantiate the same GoogleTest and json templates;
  # compiled in batches they are instantiated once per batch (build time only, issue 18). A file
  # whose file-local names clash with another's is kept apart with SKIP_UNITY_BUILD_INCLUSION.
  set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${HM_TEST_UNITY_BATCH})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${area})
endfunction()

hm_test_suite(core hm_core hm_host_hal)               # fixed point, util
hm_test_suite(shared hm_proto hm_host_hal)            # wire protocol
hm_test_suite(grid hm_core hm_host_hal)               # HIMM grid, sonar rays, VFH
hm_test_suite(motion hm_core hm_host_hal)             # HAL, encoders, kinematics, HC-SR04 driver
hm_test_suite(firmware hm_app hm_core hm_host_hal)    # behaviours, scheduler, landmarks, firmware app
hm_test_suite(sim hm_sim_world hm_sim hm_host_hal)    # world loader, robot physics, sensor models, runner
hm_test_suite(fusion hm_fusion)                       # EKF and IMU sources
hm_test_suite(bridge hm_mapping hm_link hm_fusion)    # global map, exploration, export, serial link
hm_test_suite(slam hm_slam hm_mapping hm_fusion)       # pseudo-scans, scan matcher, pose graph, re-render
hm_test_suite(badinput hm_sim_world hm_core hm_host_hal hm_link)  # bad inputs, exact errors (issue 8)
hm_test_suite(faults hm_sim hm_sim_world hm_host_hal)  # link fault injection, board resets, bridge restarts

# Extra (non-GoogleTest) tests an area registers live in tests/<area>/tests.cmake.
file(GLOB _extra CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/tests.cmake)
foreach(f ${_extra})
  include(${f})
endforeach()
