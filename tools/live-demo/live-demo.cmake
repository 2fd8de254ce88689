# tools/live-demo: handymap-live-demo, a synthetic exploration on the live view (included from
# bridge/extra.cmake once hm_live exists).
find_package(CLI11 CONFIG REQUIRED)
add_executable(handymap-live-demo ${CMAKE_CURRENT_LIST_DIR}/main.cpp)
target_link_libraries(handymap-live-demo PRIVATE hm_live CLI11::CLI11)
hm_host_target(handymap-live-demo)
