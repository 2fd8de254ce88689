# bridge/extra.cmake: the serial link library and the handymap-bridge program.
#   src/link/ -> hm_link (libserialport)     app/ -> handymap-bridge (CLI11, hm_live for --http
#   src/check/ -> hm_check (--check)                            and report.html)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
find_package(CLI11 CONFIG REQUIRED)

hm_bridge_lib(hm_link link hm_proto hm_fusion hm_mapping hm_slam PkgConfig::SERIALPORT)

# src/check/ -> hm_check (handymap-bridge --check). Its pin table is made from the boards' pin maps
# (mcu/boards/*/pins.hpp, the one source of truth) by tools/wiring-guide --hints at build time.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(_pins_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(_pins_gen ${_pins_gen_dir}/hm/bridge/check/board_pins_gen.hpp)
file(GLOB _board_pin_maps CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/mcu/boards/*/pins.hpp
     ${CMAKE_SOURCE_DIR}/mcu/boards/*/hm_board_config.hpp)
add_custom_command(OUTPUT ${_pins_gen}
  COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/tools/wiring-guide --hints ${_pins_gen}
  DEPENDS ${CMAKE_SOURCE_DIR}/tools/wiring-guide ${_board_pin_maps}
  COMMENT "Pin table of the board check from mcu/boards/*/pins.hpp" VERBATIM)
hm_bridge_lib(hm_check check hm_link)
if(TARGET hm_check)
  target_sources(hm_check PRIVATE ${_pins_gen})
  target_include_directories(hm_check PRIVATE ${_pins_gen_dir})
endif()

file(GLOB _bridge_app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
if(_bridge_app_srcs AND TARGET hm_link)
  add_executable(handymap-bridge ${_bridge_app_srcs})
  target_link_libraries(handymap-bridge PRIVATE hm_link hm_check hm_live CLI11::CLI11)
  hm_host_target(handymap-bridge)
endif()

# Live view (bridge/src/live/ -> hm_live: cpp-httplib server, SSE, report.html; page in bridge/web/
# embedded at build time) and its synthetic demo server tools/live-demo/ (handymap-live-demo).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(Threads REQUIRED)
hm_bridge_lib(hm_live live hm_mapping PkgConfig::HTTPLIB Threads::Threads)
if(TARGET hm_live)
  include(${CMAKE_CURRENT_SOURCE_DIR}/web/embed.cmake)
  hm_live_embed_web(hm_live)
  include(${CMAKE_SOURCE_DIR}/tools/live-demo/live-demo.cmake OPTIONAL)
endif()
