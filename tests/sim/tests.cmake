# tests/sim: CTests that run the handymap-sim binary (the GoogleTest suite hm_sim_tests covers the
# runner in-process).
if(TARGET handymap-sim)
  add_test(NAME sim.runner_cli
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/runner_cli_check.sh $<TARGET_FILE:handymap-sim>
                   ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-tmp/runner_cli)
  set_tests_properties(sim.runner_cli PROPERTIES LABELS sim TIMEOUT 120)
  if(TARGET handymap-bridge)
    add_test(NAME sim.runner_pty_bridge
             COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/runner_pty_check.sh $<TARGET_FILE:handymap-sim>
                     $<TARGET_FILE:handymap-bridge> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-tmp/runner_pty)
    set_tests_properties(sim.runner_pty_bridge PROPERTIES LABELS sim TIMEOUT 60)
  endif()
endif()
