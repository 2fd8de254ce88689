# mcu/: the firmware in three rings.
#   core/  pure logic (hm_core): compiled for every board, no clock, no I/O, no C++ library.
#   hal/   interfaces only (free functions bound at link time).
#   ports/ implementations of hal/ for a CPU family; boards/ pin maps, clocks and configuration.
#   app/   the firmware app (hm_app, every board) and the AVR image handymap-fw (AVR boards).

# Board configuration header (hm_board_config.hpp) for this build.
if(HM_BOARD STREQUAL "host")
  set(HM_BOARD_DIR ${CMAKE_CURRENT_SOURCE_DIR}/boards/host)
endif()

file(GLOB HM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/src/*.cpp)
add_library(hm_core STATIC ${HM_CORE_SOURCES})
target_include_directories(hm_core PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/core/include
  ${CMAKE_CURRENT_SOURCE_DIR}/hal/include
  ${HM_BOARD_DIR})
target_link_libraries(hm_core PUBLIC hm_proto)
hm_firmware_target(hm_core)

if(HM_BOARD STREQUAL "host")
  # Every public header of mcu/ and shared/ must compile on its own, with the C++ library hidden.
  file(GLOB_RECURSE HM_FW_HEADERS CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/core/include/*.hpp ${CMAKE_CURRENT_SOURCE_DIR}/hal/include/*.hpp
       ${CMAKE_SOURCE_DIR}/shared/include/*.hpp)
  set(_hc_sources)
  foreach(h ${HM_FW_HEADERS})
    string(MAKE_C_IDENTIFIER "${h}" _id)
    set(_src ${CMAKE_CURRENT_BINARY_DIR}/header_check/${_id}.cpp)
    file(CONFIGURE OUTPUT ${_src} CONTENT "#include \"${h}\"\n")
    list(APPEND _hc_sources ${_src})
  endforeach()
  add_library(hm_header_check OBJECT ${_hc_sources})
  target_link_libraries(hm_header_check PRIVATE hm_core)
  hm_firmware_target(hm_header_check)
else()
  add_subdirectory(ports/avr)
  add_subdirectory(bench)
endif()
add_subdirectory(app)
