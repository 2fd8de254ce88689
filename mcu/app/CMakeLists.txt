# mcu/app: the firmware app.
#   hm_app      library built for every board (src/*.cpp, headers in include/hm/app/): app_init()
#               and app_step() on top of the HAL; host_sim and the tests link it with hm_host_hal.
#   handymap-fw the AVR image: main_avr.cpp + hm_app + the AVR port (AVR boards only).
#   handymap-fw-check  boards with HM_CHECK_IMAGE (the Uno): the self-test image, see below.
file(GLOB HM_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hm_app STATIC ${HM_APP_SOURCES})
target_include_directories(hm_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hm_app PUBLIC hm_core hm_proto)
hm_firmware_target(hm_app)
if(NOT HM_BOARD STREQUAL "host")
  # The app is large straight-line code called once per tick: shared prologue/epilogue routines
  # save ~1 KB of flash (the ATmega328P build is within 2 KB of its 32 KB) for a few cycles per call.
  target_compile_options(hm_app PRIVATE -mcall-prologues)
endif()

if(HM_BOARD STREQUAL "host")
  # Each public app header compiles on its own, with the C++ library hidden.
  file(GLOB HM_APP_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/include/hm/app/*.hpp)
  set(_app_hc)
  foreach(h ${HM_APP_HEADERS})
    string(MAKE_C_IDENTIFIER "${h}" _id)
    set(_src ${CMAKE_CURRENT_BINARY_DIR}/header_check/${_id}.cpp)
    file(CONFIGURE OUTPUT ${_src} CONTENT "#include \"${h}\"\n")
    list(APPEND _app_hc ${_src})
  endforeach()
  add_library(hm_app_header_check OBJECT ${_app_hc})
  target_link_libraries(hm_app_header_check PRIVATE hm_app)
  hm_firmware_target(hm_app_header_check)
else()
  add_executable(handymap-fw ${CMAKE_CURRENT_SOURCE_DIR}/main_avr.cpp)
  target_link_libraries(handymap-fw PRIVATE hm_app hm_port_avr hm_core)
  hm_firmware_target(handymap-fw)
  hm_avr_firmware(handymap-fw)
  hm_avr_flash_target(handymap-fw)
  set_target_properties(handymap-fw PROPERTIES SUFFIX ".elf")
  if(HM_CHECK_IMAGE)
    # The board's image has no room for the self-test (HM_CFG_APP_SELFTEST 0): handymap-fw-check
    # is the same app without the grid window and with the self-test, for `handymap-bridge
    # --check` (flash it with the flash-check target, then flash handymap-fw again to map).
    set(_check_defs HM_CFG_APP_GRID=0 HM_CFG_APP_SELFTEST=1)
    add_library(hm_app_check STATIC ${HM_APP_SOURCES})
    target_include_directories(hm_app_check PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(hm_app_check PUBLIC hm_core hm_proto)
    target_compile_definitions(hm_app_check PUBLIC ${_check_defs})
    target_compile_options(hm_app_check PRIVATE -mcall-prologues)
    hm_firmware_target(hm_app_check)
    add_executable(handymap-fw-check ${CMAKE_CURRENT_SOURCE_DIR}/main_avr.cpp)
    target_link_libraries(handymap-fw-check PRIVATE hm_app_check hm_port_avr hm_core)
    hm_firmware_target(handymap-fw-check)
    hm_avr_firmware(handymap-fw-check)
    hm_avr_flash_target(handymap-fw-check flash-check)
    set_target_properties(handymap-fw-check PROPERTIES SUFFIX ".elf")
  endif()
endif()
