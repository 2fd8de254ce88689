# The firmware core, app and simulated HAL compiled again with mcu/boards/uno (HM_CFG_APP_REDUCED 1:
# 16 x 16 window, one servo-swept sonar, single-channel encoders, no VFH / square / strip restore),
# for the reduced-configuration tests and for handymap-sim-uno (the handyboard preset). The host
# build's hm_core, hm_app and hm_host_hal use the host board (a mirror of the Mega); the bridge
# libraries use neither, so a program links exactly one configuration.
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

file(GLOB _hm_uno_hal_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hal/*.cpp)
add_library(hm_host_hal_uno STATIC ${_hm_uno_hal_src})
target_include_directories(hm_host_hal_uno PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/hal/include)
target_link_libraries(hm_host_hal_uno PUBLIC hm_core_uno)
hm_host_target(hm_host_hal_uno)
