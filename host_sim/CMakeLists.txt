# host_sim/: the firmware compiled natively against a simulated HAL and a simulated world.
#   hal/    the mcu/hal interfaces bound to the simulator          -> hm_host_hal
#   world/  world maps, robot physics, sensor models (no firmware)  -> hm_sim_world
#   plant/  what a firmware target drives and senses: the robot in its world, sampling schedules,
#           UART pacing, frame conversion, the inputs log (no firmware)  -> hm_sim_plant
#   pipeline/ the run pipeline every program shares: firmware-target interface, step loop,
#           peers' wiring, report and export (no firmware; compiled into hm_sim with runner/)
#   runner/ native lockstep runner (a firmware target), demos, the handymap-sim CLI -> hm_sim
#   avr/    the AVR image in simavr (a firmware target), the handymap-avrsim CLI -> hm_avrsim
file(GLOB HM_HOST_HAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hal/*.cpp)
add_library(hm_host_hal STATIC ${HM_HOST_HAL_SOURCES})
target_include_directories(hm_host_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/hal/include)
target_link_libraries(hm_host_hal PUBLIC hm_core)
hm_host_target(hm_host_hal)

file(GLOB HM_SIM_WORLD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/world/*.cpp)
if(HM_SIM_WORLD_SOURCES)
  find_package(PNG REQUIRED)
  find_package(yaml-cpp REQUIRED)
  add_library(hm_sim_world STATIC ${HM_SIM_WORLD_SOURCES})
  target_include_directories(hm_sim_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/world/include)
  target_link_libraries(hm_sim_world PUBLIC hm_geometry PNG::PNG yaml-cpp)
  target_compile_definitions(hm_sim_world PRIVATE
    HM_SIM_ROBOTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/robots"
    HM_SIM_WORLDS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/worlds"
    HM_SIM_SHARED_WORLDS_DIR="${CMAKE_SOURCE_DIR}/../shared/worlds")
  hm_host_target(hm_sim_world)

  file(GLOB HM_SIM_PLANT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plant/*.cpp)
  add_library(hm_sim_plant STATIC ${HM_SIM_PLANT_SOURCES})
  target_include_directories(hm_sim_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/plant/include)
  target_link_libraries(hm_sim_plant PUBLIC hm_sim_world)
  hm_host_target(hm_sim_plant)
endif()

include(${CMAKE_CURRENT_SOURCE_DIR}/uno.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/runner/runner.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/avr/avr.cmake OPTIONAL)
