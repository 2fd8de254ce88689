# tests/live: the live view (bridge/src/live, bridge/web).
#   hm_live_tests     GoogleTest: LiveView hub, HTTP server contract, report.html (registered here
#                     unless tests/CMakeLists.txt gets its own hm_test_suite(live ...) line)
#   live_browser_e2e  headless Chromium (playwright-core) against handymap-live-demo; screenshots go
#                     to <build>/artifacts/live.png and live-counts.png; skipped (exit 77) only
#                     when /usr/bin/chromium is absent
if(TARGET hm_live AND NOT TARGET hm_live_tests)
  hm_test_suite(live hm_live hm_link)
endif()
if(TARGET handymap-live-demo)
  add_test(NAME live_browser_e2e
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/run_browser_test.sh ${CMAKE_BINARY_DIR}/artifacts
            $<TARGET_FILE:handymap-live-demo> --http 0 --seconds 300 --speed 2 --linger 120)
  set_tests_properties(live_browser_e2e PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 240
                       LABELS "live;browser")
endif()
