# tests/wiring: the wiring guides (docs/wiring) against the pin maps they are generated from.
add_test(NAME wiring.guide COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/wiring_check.sh
                                   ${PROJECT_SOURCE_DIR})
set_tests_properties(wiring.guide PROPERTIES LABELS "tools;no-asan" TIMEOUT 60)
