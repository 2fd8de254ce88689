# tests/avrsim: the real firmware image (avr-mega2560 preset) on the emulated ATmega2560 in the
# simulated thesis room, 10 simulated seconds with the bridge in-process (mission.sh says what is
# checked). Needs handymap-avrsim (host_sim/avr) and the ELF in HM_AVR_MEGA_DIR; a missing ELF
# FAILS the test with a message. About 5-10 s wall time.
if(TARGET handymap-avrsim)
  add_test(NAME hm_avrsim_mission
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/mission.sh $<TARGET_FILE:handymap-avrsim>
            ${HM_AVR_MEGA_DIR}/mcu/app/handymap-fw.elf
            ${CMAKE_SOURCE_DIR}/host_sim/worlds/thesis_room.yaml
            ${CMAKE_BINARY_DIR}/avrsim-mission 10)
  # Not under ASan: libsimavr is not instrumented and keeps its allocations until exit.
  set_tests_properties(hm_avrsim_mission PROPERTIES LABELS "avrsim;simavr;no-asan" TIMEOUT 120)
  # The strip queue across a watchdog reset of the real image (reset.sh says what is checked):
  # 20 simulated s, reset at 10 s. About 6 s wall time.
  add_test(NAME hm_avrsim_watchdog_reset
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/reset.sh $<TARGET_FILE:handymap-avrsim>
            ${HM_AVR_MEGA_DIR}/mcu/app/handymap-fw.elf
            ${CMAKE_SOURCE_DIR}/host_sim/worlds/thesis_room.yaml
            ${CMAKE_BINARY_DIR}/avrsim-reset 20 10)
  set_tests_properties(hm_avrsim_watchdog_reset PROPERTIES LABELS "avrsim;simavr;no-asan"
                                                           TIMEOUT 120)
  # handymap-bridge --check against the emulated board over a pty, a good board and one with three
  # wiring faults at once (check.sh says what is checked). Real time: about 10 s.
  if(TARGET handymap-bridge)
    add_test(NAME hm_avrsim_board_check
      COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/check.sh $<TARGET_FILE:handymap-avrsim>
              $<TARGET_FILE:handymap-bridge> ${HM_AVR_MEGA_DIR}/mcu/app/handymap-fw.elf
              ${CMAKE_SOURCE_DIR}/host_sim/worlds/thesis_room.yaml ${CMAKE_BINARY_DIR}/avrsim-check)
    set_tests_properties(hm_avrsim_board_check PROPERTIES LABELS "avrsim;simavr;no-asan" TIMEOUT 120)
  endif()
endif()

# The Uno's images on the emulated ATmega328P (handymap-avrsim-uno): a 10 s mission of the mapping
# image with the HandyBoard robot in the lab arena (the Uno's stack high-water measured), and the
# board check against the check image and the mapping image (check_uno.sh). About 3 + 10 s.
if(TARGET handymap-avrsim-uno)
  add_test(NAME hm_avrsim_uno_mission
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/mission.sh $<TARGET_FILE:handymap-avrsim-uno>
            ${HM_AVR_UNO_DIR}/mcu/app/handymap-fw.elf
            ${CMAKE_SOURCE_DIR}/host_sim/worlds/lab_arena.yaml
            ${CMAKE_BINARY_DIR}/avrsim-uno-mission 10 uno 1)
  set_tests_properties(hm_avrsim_uno_mission PROPERTIES LABELS "avrsim;simavr;no-asan" TIMEOUT 120)
  if(TARGET handymap-bridge)
    add_test(NAME hm_avrsim_uno_board_check
      COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/check_uno.sh $<TARGET_FILE:handymap-avrsim-uno>
              $<TARGET_FILE:handymap-bridge> ${HM_AVR_UNO_DIR}
              ${CMAKE_SOURCE_DIR}/host_sim/worlds/lab_arena.yaml ${CMAKE_BINARY_DIR}/avrsim-uno-check)
    set_tests_properties(hm_avrsim_uno_board_check PROPERTIES LABELS "avrsim;simavr;no-asan"
                                                              TIMEOUT 120)
  endif()
endif()
