# host_sim/runner: the lockstep runner (hm_sim) and the handymap-sim program.
#   hm_sim_pipeline  the run pipeline of host_sim/pipeline (loop, live view of a run, report,
#                export), the link peers (bridge in-process, pty, scripted): no
#                firmware, built once
#   hm_sim       the lockstep runner, fault peer, session, demos, firmware build info: built once per
#                firmware configuration (hm_sim_uno) because they include that firmware
#   handymap-sim CLI (CLI11)
# hm_link, hm_mapping, hm_fusion and hm_live are defined later (bridge/), which
# target_link_libraries allows.
if(TARGET hm_sim_world AND TARGET hm_app)
  find_package(CLI11 CONFIG REQUIRED)
  # The firmware-free part (pipeline/, the link peers, the session) is compiled once and shared by
  # both configurations; only the sources that include the firmware app are built per firmware.
  file(GLOB HM_SIM_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/*.cpp)
  list(APPEND HM_SIM_PIPELINE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/runner/peers.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/runner/fault_peer.cpp)
  add_library(hm_sim_pipeline STATIC ${HM_SIM_PIPELINE_SOURCES})
  target_include_directories(hm_sim_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/runner/include
                                                    ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/include)
  target_link_libraries(hm_sim_pipeline PUBLIC hm_sim_plant hm_sim_world hm_link hm_mapping hm_fusion
                                               hm_live)
  hm_host_target(hm_sim_pipeline)

  file(GLOB HM_SIM_RUNNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/runner/*.cpp)
  list(REMOVE_ITEM HM_SIM_RUNNER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/runner/main.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/runner/peers.cpp ${CMAKE_CURRENT_SOURCE_DIR}/runner/fault_peer.cpp)
  add_library(hm_sim STATIC ${HM_SIM_RUNNER_SOURCES})
  target_link_libraries(hm_sim PUBLIC hm_sim_pipeline hm_app hm_host_hal)
  hm_host_target(hm_sim)

  add_executable(handymap-sim ${CMAKE_CURRENT_SOURCE_DIR}/runner/main.cpp)
  target_link_libraries(handymap-sim PRIVATE hm_sim CLI11::CLI11)
  hm_host_target(handymap-sim)

  # The same runner on the reduced (uno) firmware: the handyboard preset's servo sonar,
  # single-channel encoders and light/ground sensors.
  add_library(hm_sim_uno STATIC ${HM_SIM_RUNNER_SOURCES})
  target_link_libraries(hm_sim_uno PUBLIC hm_sim_pipeline hm_app_uno hm_host_hal_uno)
  hm_host_target(hm_sim_uno)
  add_executable(handymap-sim-uno ${CMAKE_CURRENT_SOURCE_DIR}/runner/main.cpp)
  target_link_libraries(handymap-sim-uno PRIVATE hm_sim_uno CLI11::CLI11)
  hm_host_target(handymap-sim-uno)
endif()
