# tests/replay_log: recorded third-party robot data through tools/import-log and
# handymap-bridge --replay-log (each skipped when ../shared, which holds the data, is absent).
if(TARGET handymap-bridge)
  foreach(_log udacity gopigo3 bigwheelbot)
    add_test(NAME replay_log.${_log}
             COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/${_log}_check.sh $<TARGET_FILE:handymap-bridge>
                     ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/../shared
                     ${CMAKE_BINARY_DIR}/test-tmp/replay_log_${_log})
    set_tests_properties(replay_log.${_log} PROPERTIES LABELS "bridge;no-asan" TIMEOUT 180
                                                       SKIP_RETURN_CODE 77)
  endforeach()
endif()
