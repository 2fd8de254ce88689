# bridge/extra.cmake: the serial link library and the handymap-bridge program.
#   src/link/ -> hm_link (libserialport)     app/ -> handymap-bridge (CLI11, hm_live for --http
#                                                               and report.html)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
find_package(CLI11 CONFIG REQUIRED)

hm_bridge_lib(hm_link link hm_proto hm_fusion hm_mapping hm_slam PkgConfig::SERIALPORT)

file(GLOB _bridge_app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
if(_bridge_app_srcs AND TARGET hm_link)
  add_executable(handymap-bridge ${_bridge_app_srcs})
  target_link_libraries(handymap-bridge PRIVATE hm_link hm_live CLI11::CLI11)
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
