/// @file
/// The firmware's one configuration header. Each board's hm_board_config.hpp (mcu/boards/<board>/,
/// chosen by the HM_BOARD CMake cache variable) sets what differs; everything else defaults here.
/// Feature switches are 0/1 and tested with `#if` (the build uses -Werror=undef, so a misspelt
/// switch is an error, not a silent 0).
#pragma once
#include "hm_board_config.hpp"

#ifndef HM_CFG_BOARD_NAME
#error "hm_board_config.hpp must define HM_CFG_BOARD_NAME"
#endif
/// MCU identifier sent in the Hello message (1 = ATmega2560, 2 = ATmega328P, 3 = Cortex-M3, 0 =
/// host).
#ifndef HM_CFG_MCU_ID
#define HM_CFG_MCU_ID 0
#endif
