/// @file
/// Configuration of the native (host_sim / test) build. It mirrors the ATmega2560 board so that
/// host runs and the emulated MCU run the same firmware configuration.
#pragma once
#include "../mega2560/hm_board_config.hpp"
