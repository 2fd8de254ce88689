# Arduino Mega 2560: ATmega2560, 16 MHz, 8 KB SRAM. Full configuration.
set(HM_MCU atmega2560)
set(HM_F_CPU 16000000UL)
# Flash the application may use: 256 KB less the 8 KB stk500v2 bootloader at the top.
set(HM_APP_FLASH_BYTES 253952)
set(HM_RAM_BYTES 8192)
set(HM_STACK_RESERVE_BYTES 1024 CACHE STRING "Bytes of SRAM the build must leave free for the stack")
set(HM_BOARD_DIR ${CMAKE_SOURCE_DIR}/mcu/boards/mega2560)
# avrdude settings of the board's Arduino bootloader (stk500v2, "wiring"), for the flash target.
set(HM_AVRDUDE_PART m2560)
set(HM_AVRDUDE_PROGRAMMER wiring)
set(HM_AVRDUDE_BAUD 115200)
include(HmAvrCommon)
