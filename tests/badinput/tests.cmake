# tests/badinput: the programs' bad-input table (cli_cases.tsv: exit code and exact stderr line per
# case). The GoogleTest side (loaders, serial ports, handshake, firmware readings) is
# hm_badinput_tests. Cases of a program that is not built are reported PENDING, not failed.
add_test(NAME badinput_cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/badinput/run_cli_cases.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_SOURCE_DIR})
set_tests_properties(badinput_cli PROPERTIES LABELS badinput TIMEOUT 300)
