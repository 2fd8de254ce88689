# tests/golden: committed golden outputs. golden.runs replays the recorded runs under replay/ and
# runs the short simulations under sim/, and compares the hashes of their outputs with the
# committed ones (regenerate: tests/golden/golden_check.sh SIM SIM_UNO SRC TMP --update, and say
# why in the commit).
if(TARGET handymap-sim AND TARGET handymap-sim-uno)
  add_test(NAME golden.runs
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/golden_check.sh $<TARGET_FILE:handymap-sim>
                   $<TARGET_FILE:handymap-sim-uno> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-tmp/golden_runs)
  set_tests_properties(golden.runs PROPERTIES LABELS sim TIMEOUT 300)
endif()
