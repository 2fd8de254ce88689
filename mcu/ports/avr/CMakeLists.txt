# mcu/ports/avr: the mcu/hal interfaces on AVR registers (hm_port_avr).
file(GLOB HM_PORT_AVR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hm_port_avr STATIC ${HM_PORT_AVR_SOURCES})
target_include_directories(hm_port_avr PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${HM_BOARD_DIR})
target_link_libraries(hm_port_avr PUBLIC hm_core)
hm_firmware_target(hm_port_avr)
