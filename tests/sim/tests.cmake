# tests/sim: CTests that run the handymap-sim binary (the GoogleTest suite hm_sim_tests covers the
# runner in-process).
if(TARGET handymap-sim)
  add_test(NAME sim.runner_cli
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/runner_cli_check.sh $<TARGET_FILE:handymap-sim>
                   ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-tmp/runner_cli)
  set_tests_properties(sim.runner_cli PROPERTIES LABELS sim TIMEOUT 120)
  # The noise-free robot: fused error within 1 cm of the odometry's, corrections off and on.
  add_test(NAME sim.fusion_noise_free
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/fusion_noise_free_check.sh $<TARGET_FILE:handymap-sim>
                   ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-tmp/fusion_noise_free)
  set_tests_properties(sim.fusion_noise_free PROPERTIES LABELS sim TIMEOUT 120)
  # Rest stops against gyro bias drift (issue 13): apartment, thesis robot, seeds 4-6, 600 s off
  # and on (tools/quality --extra="--rest-stops off" compares the whole suite).
  # This and the exploration runs below are whole-system simulations of up to 1800 s: the Release
  # pass runs them; under ASan (tools/test.sh) they would add a minute and reach no code that the
  # unit suites and hm_sim_tests' short sessions do not, so they carry no-asan.
  add_test(NAME sim.rest_stops
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/rest_stops_check.sh $<TARGET_FILE:handymap-sim>
                   ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-tmp/rest_stops)
  set_tests_properties(sim.rest_stops PROPERTIES LABELS "sim;no-asan" TIMEOUT 240)
  # Map-based correction (issue 13): corridor_loop, thesis robot, seeds 1-3, --slam off and on.
  add_test(NAME sim.slam
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/slam_check.sh $<TARGET_FILE:handymap-sim>
                   ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-tmp/slam)
  set_tests_properties(sim.slam PROPERTIES LABELS "sim;no-asan" TIMEOUT 240)
  # Issue 15: exploration through a 0.6 m door must not end "done" with the second room unknown
  # (coverage >= 0.95, done, 0 collisions; about 25 s in the Debug build). It failed before the
  # firmware's VFH smoothing went from l = 5 to l = 2 (done at 501 s, coverage 0.673).
  # Exploration that finishes (issue 15): a 0.6 m door (thesis robot; seed 3 leaves the door's
  # jambs smeared shut and needs a probe), a corridor loop longer than the sonar sees down and an
  # apartment (noise-free robot, so that only the explorer and the model are judged).
  foreach(c "doors door_rooms thesis 600 1" "doors_seed3 door_rooms thesis 600 3"
            "corridor_loop corridor_loop thesis_ideal 900 1" "apartment apartment thesis_ideal 1800 1")
    separate_arguments(a UNIX_COMMAND "${c}")
    list(GET a 0 name)
    list(SUBLIST a 1 4 args)
    add_test(NAME sim.explore_${name}
             COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/explore_check.sh $<TARGET_FILE:handymap-sim>
                     ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-tmp/explore_${name} ${args})
    set_tests_properties(sim.explore_${name} PROPERTIES LABELS "sim;explore;no-asan" TIMEOUT 180)
  endforeach()
  if(TARGET handymap-bridge)
    add_test(NAME sim.runner_pty_bridge
             COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/runner_pty_check.sh $<TARGET_FILE:handymap-sim>
                     $<TARGET_FILE:handymap-bridge> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-tmp/runner_pty)
    # Real time (20 s) in the Release pass only: under ASan the bridge binary's serial path is
    # LinkFirmware.RealBridgeBinaryOverPty's.
    set_tests_properties(sim.runner_pty_bridge PROPERTIES LABELS "sim;no-asan" TIMEOUT 60)
  endif()
endif()

# The handyboard preset on the reduced (uno) firmware: servo-swept sonar, single-channel encoders.
if(TARGET handymap-sim-uno)
  add_test(NAME sim.handyboard_on_uno_firmware
    COMMAND sh -c "rm -rf \"$2\" && \"$1\" --world \"$3\" --robot handyboard --max-sim-s 60 --progress-s 0 --out \"$2\" >/dev/null && python3 -c \"import json,sys; r=json.load(open(sys.argv[1])); f=r['firmware']; assert f['board']=='uno' and f['sonar_count']==1, f; assert r['distance_m']>0.5, r['distance_m']; assert r['link']['crc_errors']==0; assert r['coverage']>0.05, r['coverage']; u=r['link']['sonar_readings_used']; n=r['firmware_counters']['sonar_readings']; assert u>=0.9*n, 'swept sonar: the bridge mapped %d of the %d readings' % (u, n); print('handyboard on uno firmware: %.1f m, coverage %.3f, %d of %d readings mapped' % (r['distance_m'], r['coverage'], u, n))\" \"$2/report.json\""
            sh $<TARGET_FILE:handymap-sim-uno> ${CMAKE_BINARY_DIR}/test-tmp/handyboard_uno
            ${CMAKE_SOURCE_DIR}/host_sim/worlds/lab_arena.yaml)
  set_tests_properties(sim.handyboard_on_uno_firmware PROPERTIES LABELS sim TIMEOUT 120)
  # The noise-free HandyBoard robot: the Uno's single-channel odometry within 0.15 m / 8 deg.
  add_test(NAME sim.handyboard_noise_free_odometry
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/handyboard_odometry_check.sh
                   $<TARGET_FILE:handymap-sim-uno> ${CMAKE_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR}/test-tmp/handyboard_odometry)
  set_tests_properties(sim.handyboard_noise_free_odometry PROPERTIES LABELS "sim;no-asan" TIMEOUT 120)
endif()

# The board's HIMM window dumped to the PC (issue 16, the HandyBoard lab's "dump the map"): the
# bridge's window.pgm / window.png, built from GridDeltas alone, must hold what the firmware's own
# RAM holds at the end of the run (window_check in report.json), on the Uno and the Mega images.
if(TARGET handymap-sim-uno)
  add_test(NAME sim.window_dump
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/window_dump_check.sh
                   $<TARGET_FILE:handymap-sim-uno> $<TARGET_FILE:handymap-sim> ${CMAKE_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR}/test-tmp/window_dump)
  set_tests_properties(sim.window_dump PROPERTIES LABELS "sim;no-asan" TIMEOUT 180)
endif()
