# mcu/app: the firmware image for the selected board.
file(GLOB HM_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(handymap-fw ${HM_APP_SOURCES})
target_link_libraries(handymap-fw PRIVATE hm_port_avr hm_core)
hm_firmware_target(handymap-fw)
hm_avr_firmware(handymap-fw)
set_target_properties(handymap-fw PROPERTIES SUFFIX ".elf")
