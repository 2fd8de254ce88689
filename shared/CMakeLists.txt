# shared/: the wire protocol compiled by both the firmware and the bridge.
file(GLOB HM_PROTO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hm_proto STATIC ${HM_PROTO_SOURCES})
target_include_directories(hm_proto PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
hm_firmware_target(hm_proto)
