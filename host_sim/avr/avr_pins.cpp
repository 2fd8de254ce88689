#include "avr_pins.hpp"

#include <sstream>
#include <stdexcept>

namespace hm::avrsim {

namespace {

constexpr PinMap kMegaPins = {"atmega2560",
                              "mega2560",
                              8,
                              'A',
                              {0, 1, 2, 3, 4, 5, 6, 7},
                              'B',
                              0,
                              "__vector_9" /* PCINT0 */,
                              'D',
                              {{0, 1}, {2, 3}},
                              true,
                              0xA0 /* TCCR4A */,
                              {0x80, 0x20},
                              {0xA8, 0xAA} /* OCR4A/B */,
                              0x28 /* PORTC */,
                              {0x80, 0x40} /* PC7, PC6 */,
                              0x128 /* OCR5A */};
constexpr PinMap kUnoPins = {"atmega328p",
                             "uno",
                             3,
                             'B',
                             {0, 2, 3, 0, 0, 0, 0, 0},
                             'C',
                             3,
                             "__vector_4" /* PCINT1 */,
                             'D',
                             {{2, 4}, {3, 7}},
                             false,
                             0x44 /* TCCR0A */,
                             {0x80, 0x20},
                             {0x47, 0x48} /* OCR0A (PD6) / OCR0B (PD5) */,
                             0x25 /* PORTB */,
                             {0x10, 0x20} /* PB4, PB5 */,
                             0x88 /* OCR1A */};

}  // namespace

const PinMap& pin_map_of(const std::string& mcu) {
  if (mcu == kMegaPins.mcu) return kMegaPins;
  if (mcu == kUnoPins.mcu) return kUnoPins;
  throw std::runtime_error("no pin map for the MCU '" + mcu + "' (atmega2560, atmega328p)");
}

// Quadrature: the world model's phase order is 00, 10, 11, 01 in (A, B) for forward motion (A
// leads); the firmware's quad_step counts 00, 01, 11, 10 as forward (B leads). The harness wires
// the model's channel A to the firmware's B input and B to A, so forward decodes as forward. A
// reversed encoder (faults.encoder_reversed) has its channels swapped once more. Single channel:
// the model's channel 0 toggles once per count and drives the firmware's A input (swapped, the B
// input, which a single-channel firmware does not read).
// Returns the index into enc_irq_: wheel * 2 + firmware channel (0 = A, 1 = B).
uint8_t encoder_input(const PinMap& pins, uint8_t wheel, uint8_t model_channel,
                      const WiringFaults& faults) {
  const bool reversed = faults.encoder_reversed[wheel & 1u];
  const bool to_b =
      pins.quadrature ? (model_channel == 0) != reversed : (model_channel != 0) != reversed;
  return static_cast<uint8_t>(wheel * 2 + (to_b ? 1 : 0));
}

std::string parse_wiring_faults(const std::string& list, WiringFaults* out) {
  WiringFaults f;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item == "left-encoder-reversed" || item == "right-encoder-reversed") {
      f.encoder_reversed[item[0] == 'r' ? 1 : 0] = true;
    } else if (item == "left-motor-reversed" || item == "right-motor-reversed") {
      f.motor_reversed[item[0] == 'r' ? 1 : 0] = true;
    } else if (item.size() == 16 && item.compare(0, 5, "sonar") == 0 &&
               item.compare(6, 10, "-unplugged") == 0 && item[5] >= '0' && item[5] <= '9') {
      const int n = item[5] - '0';
      if (n >= 8) return "'" + item + "': the harness wires sonars 0..7";
      f.unplugged_sonars |= 1u << n;
    } else {
      return "unknown wiring fault '" + item +
             "' (sonarN-unplugged, left|right-encoder-reversed, left|right-motor-reversed)";
    }
  }
  *out = f;
  return "";
}

}  // namespace hm::avrsim
