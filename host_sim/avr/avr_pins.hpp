// The boards' pin maps for the AVR harness (mcu/boards/mega2560/pins.hpp and
// mcu/boards/uno/pins.hpp in data-space addresses: the firmware headers include <avr/io.h>, so
// the values are repeated here; Hello's board name is checked) and the wiring faults on them.
// Private to host_sim/avr.
#pragma once
#include <cstdint>
#include <string>

#include "hm/avrsim/avr_mission.hpp"

namespace hm::avrsim {

/// Where one board's firmware drives and senses (the servo: 0.5 us ticks, 3000 = centre, +-1000 =
/// +-90 deg on both).
struct PinMap {
  const char* mcu;    ///< simavr core
  const char* board;  ///< Hello::board_name
  int max_sonars;     ///< sonars the pin map wires
  char trig_port;     ///< sonar i's trigger is trig_bit[i] of this port
  uint8_t trig_bit[8];
  char echo_port;  ///< sonar i's echo is bit echo_first_bit + i of this port
  uint8_t echo_first_bit;
  const char* echo_vector;  ///< the echo pin-change ISR's symbol (latency probe)
  char enc_port;            ///< wheel w's channel A / B inputs: enc_bit[w][0] / enc_bit[w][1]
  uint8_t enc_bit[2][2];
  bool quadrature;      ///< A/B decoded by the firmware; else single channel on A
  uint16_t pwm_tccr;    ///< timer control register with the COM bits of both PWM outputs
  uint8_t pwm_com[2];   ///< COMxA1 / COMxB1 mask of the left / right output
  uint16_t pwm_ocr[2];  ///< their compare registers (8-bit duty)
  uint16_t dir_port;    ///< direction pins (high = forward)
  uint8_t dir_mask[2];
  uint16_t servo_ocr;  ///< 16-bit compare register of the servo output
};

/// The pin map of simavr core @p mcu (atmega2560, atmega328p); throws std::runtime_error naming
/// the MCU for any other.
const PinMap& pin_map_of(const std::string& mcu);

/// Index into the harness's encoder inputs (wheel * 2 + firmware channel, 0 = A, 1 = B) that the
/// world model's channel @p model_channel of @p wheel drives on @p pins under @p faults.
uint8_t encoder_input(const PinMap& pins, uint8_t wheel, uint8_t model_channel,
                      const WiringFaults& faults);

}  // namespace hm::avrsim
