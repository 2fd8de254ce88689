/// @file
/// All HAL interfaces. Each is a set of free functions bound at link time: mcu/ports/avr for the
/// boards, host_sim/hal for the simulator (driven through hm/sim/sim_board.hpp).
#pragma once
#include "hm/hal/adc.hpp"
#include "hm/hal/critical.hpp"
#include "hm/hal/encoder.hpp"
#include "hm/hal/motor.hpp"
#include "hm/hal/sonar.hpp"
#include "hm/hal/system.hpp"
#include "hm/hal/time.hpp"
#include "hm/hal/uart.hpp"
