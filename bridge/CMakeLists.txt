# bridge/: the Raspberry Pi side (C++17): serial link, EKF fusion, global map, exploration, export.
#   src/geometry/ angles, bam, poses (also host_sim) -> hm_geometry
#   src/fusion/  EKF and IMU sources             -> hm_fusion
#   src/mapping/ global map, frontiers, A*, export -> hm_mapping
#   src/slam/    pseudo-scans, scan matching, keyframes, pose graph (Ceres) -> hm_slam
#   src/link/    session, strips, wire conversion, pose corrections, BridgeCore facade, serial transport -> hm_link
#   app/         handymap-bridge
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Ceres REQUIRED)

# hm_bridge_lib(name folder libs...): one static library from bridge/src/<folder>/*.cpp.
function(hm_bridge_lib name folder)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${folder}/*.cpp)
  if(NOT _srcs)
    return()
  endif()
  add_library(${name} STATIC ${_srcs})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${name} PUBLIC ${ARGN})
  hm_host_target(${name})
endfunction()

hm_bridge_lib(hm_geometry geometry)
hm_bridge_lib(hm_fusion fusion Eigen3::Eigen hm_proto hm_geometry)
hm_bridge_lib(hm_mapping mapping hm_geometry hm_proto PNG::PNG nlohmann_json::nlohmann_json)
hm_bridge_lib(hm_slam slam hm_mapping hm_fusion Ceres::ceres)

include(${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake OPTIONAL)
