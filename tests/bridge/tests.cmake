# Non-GoogleTest checks of the bridge area.

# link: the handymap-bridge binary fails cleanly on a missing port and on an unsupported baud rate
# (exit code AND message checked by the wrapper; CTest alone would ignore the code with a regex).
if(TARGET handymap-bridge)
  add_test(NAME link_bridge_missing_port
    COMMAND sh -c "out=$(\"$1\" --port /dev/nonexistent 2>&1); rc=$?; echo \"$out\"; [ $rc -eq 3 ] && echo \"$out\" | grep -qx 'handymap-bridge: serial port /dev/nonexistent: not found'"
            sh $<TARGET_FILE:handymap-bridge>)
  add_test(NAME link_bridge_bad_baud
    COMMAND sh -c "out=$(\"$1\" --port /dev/nonexistent --baud 12345 2>&1); rc=$?; echo \"$out\"; [ $rc -eq 2 ] && echo \"$out\" | grep -q 'unsupported baud rate 12345 (supported: 1200, 2400, '"
            sh $<TARGET_FILE:handymap-bridge>)
  add_test(NAME link_bridge_unknown_flag
    COMMAND sh -c "\"$1\" --port /dev/nonexistent --explore spiral >/dev/null 2>&1; rc=$?; [ $rc -ne 0 ] && [ $rc -ne 3 ]"
            sh $<TARGET_FILE:handymap-bridge>)
  set_tests_properties(link_bridge_missing_port link_bridge_bad_baud link_bridge_unknown_flag
    PROPERTIES LABELS bridge)
endif()

# link: BridgeCore against the real firmware app on the simulated HAL (own executable: it links
# the firmware, which the hm_bridge_tests suite does not).
if(TARGET hm_link AND TARGET hm_app AND TARGET hm_host_hal)
  add_executable(hm_link_firmware_tests ${CMAKE_CURRENT_LIST_DIR}/link_firmware_it.cpp)
  target_link_libraries(hm_link_firmware_tests PRIVATE hm_link hm_app hm_host_hal GTest::gtest GTest::gtest_main)
  target_compile_definitions(hm_link_firmware_tests PRIVATE HM_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  add_dependencies(hm_link_firmware_tests handymap-bridge)
  hm_host_target(hm_link_firmware_tests TESTS)
  gtest_discover_tests(hm_link_firmware_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS bridge)
endif()

# check: handymap-bridge --check's pin table, turn estimate and judgement, and its session against
# the real firmware app on the simulated HAL (own executable: it links the firmware).
if(TARGET hm_check AND TARGET hm_app AND TARGET hm_host_hal)
  add_executable(hm_check_tests ${CMAKE_CURRENT_LIST_DIR}/check_it.cpp)
  target_link_libraries(hm_check_tests PRIVATE hm_check hm_app hm_host_hal GTest::gtest GTest::gtest_main)
  hm_host_target(hm_check_tests TESTS)
  gtest_discover_tests(hm_check_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS bridge)
endif()
