# tests/replay_log: recorded third-party robot data through tools/import-log and
# handymap-bridge --replay-log (skipped when ../shared, which holds the data, is absent).
if(TARGET handymap-bridge)
  add_test(NAME replay_log.udacity
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/udacity_check.sh $<TARGET_FILE:handymap-bridge>
                   ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/../shared
                   ${CMAKE_BINARY_DIR}/test-tmp/replay_log_udacity)
  set_tests_properties(replay_log.udacity PROPERTIES LABELS "bridge;no-asan" TIMEOUT 120
                                                     SKIP_RETURN_CODE 77)
endif()
if(TARGET handymap-bridge)
  add_test(NAME replay_log.gopigo3
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/gopigo3_check.sh $<TARGET_FILE:handymap-bridge>
                   ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/../shared
                   ${CMAKE_BINARY_DIR}/test-tmp/replay_log_gopigo3)
  set_tests_properties(replay_log.gopigo3 PROPERTIES LABELS "bridge;no-asan" TIMEOUT 120
                                                     SKIP_RETURN_CODE 77)
endif()
if(TARGET handymap-bridge)
  add_test(NAME replay_log.bigwheelbot
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/bigwheelbot_check.sh
                   $<TARGET_FILE:handymap-bridge> ${PROJECT_SOURCE_DIR}
                   ${PROJECT_SOURCE_DIR}/../shared ${CMAKE_BINARY_DIR}/test-tmp/replay_log_bwb)
  set_tests_properties(replay_log.bigwheelbot PROPERTIES LABELS "bridge;no-asan" TIMEOUT 180
                                                         SKIP_RETURN_CODE 77)
endif()
