# Arduino Uno: ATmega328P, 16 MHz, 2 KB SRAM. Reduced configuration (see mcu/boards/uno).
set(HM_MCU atmega328p)
set(HM_F_CPU 16000000UL)
set(HM_RAM_BYTES 2048)
set(HM_STACK_RESERVE_BYTES 512 CACHE STRING "Bytes of SRAM the build must leave free for the stack")
set(HM_BOARD_DIR ${CMAKE_SOURCE_DIR}/mcu/boards/uno)
include(HmAvrCommon)
