# tests/live: the live view (bridge/src/live, bridge/web).
#   hm_live_tests     GoogleTest: LiveView hub, HTTP server contract, report.html (registered here
#                     unless tests/CMakeLists.txt gets its own hm_test_suite(live ...) line)
#   live_browser_e2e  headless Chromium (playwright-core) against handymap-live-demo; screenshots go
#                     to <build>/artifacts/live.png and live-counts.png; skipped (exit 77) only
#                     when /usr/bin/chromium is absent
#   live_browser_sim_e2e  the same page on a short real simulated exploration (handymap-sim: the
#                     firmware, the lab arena and the in-process bridge, paced at 5x real time),
#                     served on another loopback address (--http-bind 127.0.0.2, so the token path
#                     runs without leaving this machine) with the generated token: refused without
#                     it, the page asks for it once; known cells, robot motion, then the final
#                     report: headline panels, link/firmware counts and the plots' last points
#                     against report.json; screenshots live-sim-token.png, live-sim.png,
#                     live-sim-counts.png, live-sim-final.png
#   live.sim_http_cli handymap-sim / handymap-bridge --http: a busy port is a clear error with the
#                     documented exit code, --http 0 serves the map during the run and the linger;
#                     --http-bind/--http-token usage errors, and both programs on 127.0.0.2 with a
#                     token (generated / given) that /api/ requires
if(TARGET hm_live AND NOT TARGET hm_live_tests)
  hm_test_suite(live hm_live hm_link hm_sim)  # hm_sim: the handymap-sim live-view/report cases
endif()
if(TARGET handymap-live-demo)
  add_test(NAME live_browser_e2e
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/run_browser_test.sh ${CMAKE_BINARY_DIR}/artifacts
            $<TARGET_FILE:handymap-live-demo> --http 0 --seconds 300 --speed 2 --linger 120)
  set_tests_properties(live_browser_e2e PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 240
                       LABELS "live;browser")
endif()
if(TARGET handymap-sim)
  add_test(NAME live_browser_sim_e2e
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/run_browser_test.sh --shot live-sim --final-stat stop_reason
            --token-required --report ${CMAKE_BINARY_DIR}/test-tmp/live_sim/report.json
            ${CMAKE_BINARY_DIR}/artifacts
            $<TARGET_FILE:handymap-sim> --world ${CMAKE_SOURCE_DIR}/host_sim/worlds/lab_arena.yaml
            --max-sim-s 120 --realtime-factor 5 --progress-s 0 --http 0 --http-bind 127.0.0.2
            --http-linger 60 --out ${CMAKE_BINARY_DIR}/test-tmp/live_sim)
  set_tests_properties(live_browser_sim_e2e PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 150
                       LABELS "live;browser;sim")
  if(TARGET handymap-bridge)
    add_test(NAME live.sim_http_cli
      COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/http_cli_check.sh $<TARGET_FILE:handymap-sim>
              $<TARGET_FILE:handymap-bridge> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-tmp/live_http_cli)
    set_tests_properties(live.sim_http_cli PROPERTIES TIMEOUT 60 LABELS "live;sim")
  endif()
endif()
