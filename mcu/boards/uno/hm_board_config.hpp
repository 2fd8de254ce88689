/// @file
/// Arduino Uno (ATmega328P, 16 MHz, 2 KB SRAM): the reduced firmware configuration.
/// Values are read by mcu/core/include/hm/core/config.hpp; anything not set here takes its default.
#pragma once
#define HM_CFG_BOARD_NAME "uno"
#define HM_CFG_MCU_ID 2
