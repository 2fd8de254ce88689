/// @file
/// Arduino Uno (ATmega328P, 16 MHz, 2 KB SRAM): the reduced firmware configuration.
/// Values are read by mcu/core/include/hm/core/config.hpp; anything not set here takes its default.
#pragma once
#define HM_CFG_BOARD_NAME "uno"
#define HM_CFG_MCU_ID 2

// --- Motion / sonar hardware (HAL, encoders, HC-SR04) ---
/// Number of HC-SR04 sonars wired: one on the sweep servo (the pin map has room for 3).
#define HM_CFG_SONAR_COUNT 1
/// 1: one sonar on the sweep servo (HandyBoard lab setup); 0: fixed ring.
#define HM_CFG_SONAR_SWEEP 1
/// Capacity of the port's echo-edge queue (all sensors), entries of 6 bytes.
#define HM_CFG_SONAR_EDGE_QUEUE 8
/// 1: quadrature (A/B) encoders; 0: single-channel, direction from the motor command.
#define HM_CFG_ENCODER_QUADRATURE 0
/// The gear motors' time constant (host_sim/robots/handyboard.yaml: motor_tau_s 0.08): a reversed
/// wheel's edges keep the old direction until the modelled wheel has slowed through zero.
#define HM_CFG_MOTOR_TAU_MS 80
/// UART to the bridge: default baud and ring buffer sizes (bytes, powers of two <= 256). The
/// transmit ring holds two largest frames: at 64 B (one) the emulated mission
/// (hm_avrsim_uno_mission) got 34-38 of its 50 Telemetry frames through, at 128 B 44.
#define HM_CFG_UART_BAUD 115200UL
#define HM_CFG_UART_RX_BYTES 64
#define HM_CFG_UART_TX_BYTES 128

// --- Mapping core (HIMM grid, sonar rays, VFH; see mcu/core/docs/grid.md) ---
/// Active window 16 x 16 cells of 50 mm (0.8 m square), mapped on board: 128 B of cells + 23 B
/// GridView, 51 B strip queue (2 strips of 16 cells, sealed and kept across a watchdog reset in
/// .noinit), 20 B delta tracker (16 blocks of 2 x 8 cells, 8-bit sums) = 222 B; the rest of the
/// image 1035 B. The whole image: 1257 B static RAM, 791 B left for the stack (reserve 512 B; 277
/// B high-water measured in emulation, hm_avrsim_uno_mission), 31,572 B of the 32,256 B optiboot
/// leaves (with LTO, cmake/boards/uno.cmake). 32 x 32 would be about 1711 B static + ~270 B
/// measured high-water + the 128 B margin = ~2110 B: over, and under the 512 B build reserve (the
/// 128 B tx ring costs the 64 B that made it fit before); 48 x 48 would need ~1 KB less of the
/// rest.
#define HM_CFG_GRID_W 16
#define HM_CFG_GRID_H 16
#define HM_CFG_GRID_CELL_MM 50
/// Strips as long as the window's edge (a 254-cell EvictedStrip would be 134 B on the stack).
#define HM_CFG_GRID_STRIP_MAX_CELLS (HM_CFG_GRID_W > HM_CFG_GRID_H ? HM_CFG_GRID_W : HM_CFG_GRID_H)
/// The HandyBoard lab's counts 0..10 (+3 hit, -1 pass-through); decay off; GRO off.
#define HM_CFG_GRID_CEILING 10
#define HM_CFG_GRID_DECAY_TICKS 0
#define HM_CFG_GRID_GRO 0
/// VFH parameters (not built here: HM_CFG_APP_VFH 0 below, the behaviours steer on raw ranges):
/// 36 sectors of 10 deg over radius 7 cells (the region must fit the 16-cell window), l = 3.
#define HM_CFG_VFH_SECTORS 36
#define HM_CFG_VFH_RADIUS_CELLS 7
#define HM_CFG_VFH_SMOOTH_L 3
#define HM_CFG_VFH_A 27
#define HM_CFG_VFH_B 3
#define HM_CFG_VFH_TAU_LOW 800
#define HM_CFG_VFH_TAU_HIGH 1600

// --- Firmware app (mcu/app/include/hm/app/app_config.hpp; HM_CFG_APP_REDUCED defaults to 1 here)
/// On-board grid window with strips and 8-bit-sum deltas; no VFH, no square / final-turn motion
/// executor, no StripRestore.
#ifndef HM_CFG_APP_GRID  // the check image (handymap-fw-check) builds without the grid
#define HM_CFG_APP_GRID 1
#endif
#define HM_CFG_APP_VFH 0
/// The HandyBoard robot's sonar sits on a servo 50 mm ahead of the robot's centre, on the
/// servo's axis (host_sim/robots/handyboard.yaml: servo_mounts [0.050, 0, 0]).
#define HM_CFG_APP_SONAR_ORIGIN_X_MM 50
#define HM_CFG_APP_SONAR_ORIGIN_Y_MM 0
#define HM_CFG_APP_SONAR_RING_MM 0
