# tests/flash: the AVR presets' flash target (tools/flash.sh, avrdude) checked without a board.
add_test(NAME flash.target
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/flash_check.sh ${HM_AVR_MEGA_DIR} ${HM_AVR_UNO_DIR})
set_tests_properties(flash.target PROPERTIES LABELS "flash;no-asan" TIMEOUT 120)
