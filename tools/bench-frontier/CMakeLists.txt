# bench-frontier: frontier detection full vs incremental (1000^2 and 4000^2), the naive full scan
# (1000^2), and map export (1000^2). The mapping sources are compiled into this target at -O2
# whatever CMAKE_BUILD_TYPE is, so a Debug tree still measures optimised code.
find_package(PNG REQUIRED)
find_package(nlohmann_json REQUIRED)
file(GLOB _hm_mapping_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bridge/src/mapping/*.cpp
     ${CMAKE_SOURCE_DIR}/bridge/src/geometry/*.cpp)
add_executable(bench-frontier EXCLUDE_FROM_ALL main.cpp ${_hm_mapping_srcs})
target_include_directories(bench-frontier PRIVATE ${CMAKE_SOURCE_DIR}/bridge/include ${CMAKE_SOURCE_DIR}/shared/include)
target_link_libraries(bench-frontier PRIVATE PNG::PNG nlohmann_json::nlohmann_json)
target_compile_options(bench-frontier PRIVATE -O2)
hm_host_target(bench-frontier NO_PCH)
