/// @file
/// Arduino Mega 2560 (ATmega2560, 16 MHz, 8 KB SRAM): the full firmware configuration.
/// Values are read by mcu/core/include/hm/core/config.hpp; anything not set here takes its default.
#pragma once
#define HM_CFG_BOARD_NAME "mega2560"
#define HM_CFG_MCU_ID 1
