# tests/firmware/reduced: the firmware app in the reduced configuration of the uno board
# (hm_app_uno, hm_core_uno, hm_host_hal_uno: host_sim/uno.cmake) on the simulated HAL.
file(GLOB _hm_uno_test_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/reduced/*_test.cpp)
add_executable(hm_firmware_reduced_tests ${_hm_uno_test_src})
target_link_libraries(hm_firmware_reduced_tests PRIVATE
  hm_app_uno hm_core_uno hm_host_hal_uno GTest::gtest GTest::gtest_main)
hm_host_target(hm_firmware_reduced_tests TESTS)
gtest_discover_tests(hm_firmware_reduced_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS firmware)
