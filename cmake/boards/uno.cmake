# Arduino Uno: ATmega328P, 16 MHz, 2 KB SRAM. Reduced configuration (see mcu/boards/uno).
set(HM_MCU atmega328p)
set(HM_F_CPU 16000000UL)
# Flash the application may use: 32 KB less the 512 B optiboot takes at the top.
set(HM_APP_FLASH_BYTES 32256)
set(HM_RAM_BYTES 2048)
set(HM_STACK_RESERVE_BYTES 512 CACHE STRING "Bytes of SRAM the build must leave free for the stack")
set(HM_BOARD_DIR ${CMAKE_SOURCE_DIR}/mcu/boards/uno)
# avrdude settings of the board's Arduino bootloader (optiboot, "arduino"), for the flash target.
set(HM_AVRDUDE_PART m328p)
set(HM_AVRDUDE_PROGRAMMER arduino)
set(HM_AVRDUDE_BAUD 115200)
# The image has no flash left for the board self-test: build the separate check image too.
set(HM_CHECK_IMAGE ON)
include(HmAvrCommon)
# With the on-board grid window the image does not fit the 32 KB flash as separately optimised
# units (~35 KB): link-time optimisation and linker relaxation (rcall/rjmp for near calls) bring it
# to 30.6 KB. (app_init() and link_poll() are noinline so that LTO does not fold their frames into
# main()'s, under every task.)
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
add_compile_options(-mrelax)
add_link_options(-mrelax)
