# fault-table: link fault rate vs frames lost, resync time, map coverage and accuracy against the
# fault-free run with the same seed (the table for the note; tools/fault-table/README-style usage
# in main.cpp). Runs whole simulated missions: build it Release for speed.
if(NOT TARGET hm_sim)
  return()
endif()
add_executable(fault-table main.cpp)
target_link_libraries(fault-table PRIVATE hm_sim)
target_compile_definitions(fault-table PRIVATE HM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
hm_host_target(fault-table)
