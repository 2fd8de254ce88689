# bench-host: EKF step timing (fixed-size Eigen filter vs the dynamic-size baseline) for
# tools/bench. The fusion sources are compiled into this target at -O2 whatever
# CMAKE_BUILD_TYPE is, so a Debug tree still measures optimised code (as bench-frontier does).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
file(GLOB _hm_fusion_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bridge/src/fusion/*.cpp)
if(NOT _hm_fusion_srcs)
  return()
endif()
add_executable(bench-host EXCLUDE_FROM_ALL main.cpp ${_hm_fusion_srcs})
target_include_directories(bench-host PRIVATE ${CMAKE_SOURCE_DIR}/bridge/include)
target_link_libraries(bench-host PRIVATE Eigen3::Eigen hm_core hm_geometry)
target_compile_options(bench-host PRIVATE -O2)
hm_host_target(bench-host NO_PCH)
