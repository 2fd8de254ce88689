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
/// 1: quadrature (A/B) encoders; 0: single-channel, direction from the last motor command.
#define HM_CFG_ENCODER_QUADRATURE 1
/// UART to the bridge: default baud and ring buffer sizes (bytes, powers of two <= 256).
#define HM_CFG_UART_BAUD 115200UL
#define HM_CFG_UART_RX_BYTES 64
#define HM_CFG_UART_TX_BYTES 64

// --- Mapping core (HIMM grid, sonar rays, VFH; see mcu/core/docs/grid.md) ---
/// Active window 40 x 40 cells of 50 mm (2 m square): 800 B of cells + 16 B bookkeeping.
#define HM_CFG_GRID_W 40
#define HM_CFG_GRID_H 40
#define HM_CFG_GRID_CELL_MM 50
/// The HandyBoard lab's counts 0..10 (+3 hit, -1 pass-through); decay off; GRO off.
#define HM_CFG_GRID_CEILING 10
#define HM_CFG_GRID_DECAY_TICKS 0
#define HM_CFG_GRID_GRO 0
/// VFH: 36 sectors of 10 deg over radius 8 cells (0.4 m), l = 3, m = c^2 (27 - 3 d): 194 B.
#define HM_CFG_VFH_SECTORS 36
#define HM_CFG_VFH_RADIUS_CELLS 8
#define HM_CFG_VFH_SMOOTH_L 3
#define HM_CFG_VFH_A 27
#define HM_CFG_VFH_B 3
#define HM_CFG_VFH_TAU_LOW 800
#define HM_CFG_VFH_TAU_HIGH 1600
