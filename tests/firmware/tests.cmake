# tests/firmware/reduced: the firmware app in the reduced configuration of the uno board, on the
# simulated HAL. The host build compiles hm_core, hm_app and hm_host_hal with the host board (a
# mirror of the Mega); here the same sources are compiled again with mcu/boards/uno instead (so
# HM_CFG_APP_REDUCED 1: 16 x 16 window, 8-bit delta sums, no square executor, no strip restore)
# into hm_firmware_reduced_tests.
set(_hm_uno_board ${CMAKE_SOURCE_DIR}/mcu/boards/uno)

file(GLOB _hm_uno_core_src CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/mcu/core/src/*.cpp)
add_library(hm_core_uno STATIC ${_hm_uno_core_src})
target_include_directories(hm_core_uno PUBLIC
  ${CMAKE_SOURCE_DIR}/mcu/core/include ${CMAKE_SOURCE_DIR}/mcu/hal/include ${_hm_uno_board})
target_link_libraries(hm_core_uno PUBLIC hm_proto)
hm_firmware_target(hm_core_uno)

file(GLOB _hm_uno_app_src CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/mcu/app/src/*.cpp)
add_library(hm_app_uno STATIC ${_hm_uno_app_src})
target_include_directories(hm_app_uno PUBLIC ${CMAKE_SOURCE_DIR}/mcu/app/include)
target_link_libraries(hm_app_uno PUBLIC hm_core_uno)
hm_firmware_target(hm_app_uno)

file(GLOB _hm_uno_hal_src CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host_sim/hal/*.cpp)
add_library(hm_host_hal_uno STATIC ${_hm_uno_hal_src})
target_include_directories(hm_host_hal_uno PUBLIC ${CMAKE_SOURCE_DIR}/host_sim/hal/include)
target_link_libraries(hm_host_hal_uno PUBLIC hm_core_uno)
hm_host_target(hm_host_hal_uno)

file(GLOB _hm_uno_test_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/reduced/*_test.cpp)
add_executable(hm_firmware_reduced_tests ${_hm_uno_test_src})
target_link_libraries(hm_firmware_reduced_tests PRIVATE
  hm_app_uno hm_core_uno hm_host_hal_uno GTest::gtest GTest::gtest_main)
hm_host_target(hm_firmware_reduced_tests)
gtest_discover_tests(hm_firmware_reduced_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS firmware)
