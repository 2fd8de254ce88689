/// @file
/// HAL sonar: trigger pins and timestamped echo edges for HC-SR04-style sensors.
/// The port timestamps every echo pin change in an interrupt and queues it; the core driver
/// (hm/core/hcsr04.hpp) polls the queue and never blocks. Sensor indices are
/// 0..HM_CFG_SONAR_COUNT-1 (hm_board_config.hpp).
#pragma once
#include <stdint.h>

namespace hm {
namespace hal {

/// One echo pin change captured by the port.
struct SonarEdge {
  uint32_t t_us;   ///< hal::time_us() at the edge (ISR latency included, a few us on AVR)
  uint8_t sensor;  ///< sensor index
  uint8_t level;   ///< 1 = rising (pin went high), 0 = falling
};

/// Drives the trigger pin of @p sensor high (@p high true) or low. The core holds it high for at
/// least 10 us; the sensor fires on the falling edge. Out-of-range @p sensor: HM_ASSERT.
void sonar_trigger(uint8_t sensor, bool high);

/// Takes the oldest queued echo edge of any sensor into @p out. Returns false (and leaves @p out
/// untouched) when the queue is empty. Never blocks.
bool sonar_take_edge(SonarEdge* out);

/// Edges lost because the port's edge queue was full, since boot (saturates at 65535).
uint16_t sonar_dropped_edges();

}  // namespace hal
}  // namespace hm
