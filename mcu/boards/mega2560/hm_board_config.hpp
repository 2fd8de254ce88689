/// @file
/// Arduino Mega 2560 (ATmega2560, 16 MHz, 8 KB SRAM): the full firmware configuration.
/// Values are read by mcu/core/include/hm/core/config.hpp; anything not set here takes its default.
#pragma once
#define HM_CFG_BOARD_NAME "mega2560"
#define HM_CFG_MCU_ID 1

// --- Motion / sonar hardware (HAL, encoders, HC-SR04) ---
/// Number of HC-SR04 sonars wired (ring of 8 at 45 deg, sensor 0 straight ahead, CCW order).
#define HM_CFG_SONAR_COUNT 8
/// 1: one sonar on the sweep servo (HandyBoard lab setup); 0: fixed ring.
#define HM_CFG_SONAR_SWEEP 0
/// Capacity of the port's echo-edge queue (all sensors), entries of 6 bytes.
#define HM_CFG_SONAR_EDGE_QUEUE 16
/// 1: quadrature (A/B) encoders; 0: single-channel, direction from the last motor command.
#define HM_CFG_ENCODER_QUADRATURE 1
/// UART to the bridge: default baud and ring buffer sizes (bytes, powers of two <= 256).
#define HM_CFG_UART_BAUD 115200UL
#define HM_CFG_UART_RX_BYTES 128
#define HM_CFG_UART_TX_BYTES 256

// --- Mapping core (HIMM grid, sonar rays, VFH; see mcu/core/docs/grid.md) ---
/// Active window 80 x 80 cells of 50 mm (4 m square): 3200 B of cells + 23 B GridView, 331 B strip
/// queue, 427 B delta tracker = 3981 B; the rest of the image 2239 B. The whole image: 6220 B
/// static RAM (1972 B left for the stack, reserve 1 KB; 374 B high-water measured in emulation,
/// hm_avrsim_mission). 90 x 90 fits with a 256 B margin (7154 B static + 374 B measured
/// high-water = 7528 B; tools/quality at 90 x 90 maps no better than at 80 x 80); 96 x 96 is 7781 B
/// static (over by ~220 B); 92 and 94 cost far more in delta blocks (no divisor of their edge makes
/// blocks near 36 cells).
#define HM_CFG_GRID_W 80
#define HM_CFG_GRID_H 80
#define HM_CFG_GRID_CELL_MM 50
/// HIMM counts 0..14 (+3 hit, -1 pass-through); decay off; growth-rate operator off.
#define HM_CFG_GRID_CEILING 14
#define HM_CFG_GRID_DECAY_TICKS 0
#define HM_CFG_GRID_GRO 0
/// VFH: 72 sectors of 5 deg over a circular region of radius 16 cells (0.8 m), l = 2. The smoothing
/// spreads each cell over +-l sectors: with l = 5 (+-25 deg) the two jambs of a 0.6 m door filled
/// every sector through it from further than about 0.5 m, so the robot was turned away from doors
/// it was sent through (issue 15); with l = 2 (+-10 deg) the door is open from 0.8 m head-on.
#define HM_CFG_VFH_SECTORS 72
#define HM_CFG_VFH_RADIUS_CELLS 16
#define HM_CFG_VFH_SMOOTH_L 2

// --- Robot geometry: the thesis robot (host_sim/robots/thesis.yaml) ---
// 42 mm wheels, 150 mm between the wheel contact points, quadrature encoders with 48 counts per
// wheel turn (encoder on the wheel shaft, so no gear factor).
#define HM_CFG_APP_WHEEL_DIAMETER_UM 42000UL
#define HM_CFG_APP_WHEEL_BASE_UM 150000UL
#define HM_CFG_APP_COUNTS_PER_MOTOR_REV 48
#define HM_CFG_APP_GEAR_NUM 1
#define HM_CFG_APP_GEAR_DEN 1
#define HM_CFG_APP_SONAR_RING_MM 90
