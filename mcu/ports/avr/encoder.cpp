// AVR wheel encoders: all four channels on one port, interrupting either through one pin-change
// group (Uno) or through four any-edge external interrupts INT0..INT3 (Mega); every interrupt
// runs the same decoder. Quadrature builds decode with the core's state table (hm::quad_step);
// single-channel builds count every edge of channel A.
#include <avr/interrupt.h>
#include <avr/io.h>

#include "hm/core/config.hpp"
#include "hm/core/encoder.hpp"
#include "hm/hal/encoder.hpp"
#include "pins.hpp"
#include "port.hpp"

#ifndef HM_CFG_ENCODER_QUADRATURE
#error "hm_board_config.hpp must define HM_CFG_ENCODER_QUADRATURE"
#endif

namespace hm {
namespace avr {
namespace {
constexpr uint8_t kEncMask = static_cast<uint8_t>(_BV(HM_PIN_ENC_LA) | _BV(HM_PIN_ENC_LB) |
                                                  _BV(HM_PIN_ENC_RA) | _BV(HM_PIN_ENC_RB));
volatile uint16_t g_left = 0;
volatile uint16_t g_right = 0;
volatile uint16_t g_invalid = 0;
uint8_t g_prev_left = 0;  // last AB state (ISR only)
uint8_t g_prev_right = 0;

inline uint8_t ab(uint8_t pins, uint8_t a_bit, uint8_t b_bit) {
  const uint8_t a = (pins & static_cast<uint8_t>(1u << a_bit)) != 0 ? 2u : 0u;
  const uint8_t b = (pins & static_cast<uint8_t>(1u << b_bit)) != 0 ? 1u : 0u;
  return static_cast<uint8_t>(a | b);
}
}  // namespace

void encoder_init() {
  HM_PIN_ENC_DDR = static_cast<uint8_t>(HM_PIN_ENC_DDR & ~kEncMask);
  HM_PIN_ENC_PORT =
      static_cast<uint8_t>(HM_PIN_ENC_PORT | kEncMask);  // pull-ups for open-collector sensors
  const uint8_t pins = HM_PIN_ENC_PIN;
  g_prev_left = ab(pins, HM_PIN_ENC_LA, HM_PIN_ENC_LB);
  g_prev_right = ab(pins, HM_PIN_ENC_RA, HM_PIN_ENC_RB);
#if HM_PIN_ENC_EXTINT
  static_assert(
      HM_PIN_ENC_LA == 0 && HM_PIN_ENC_LB == 1 && HM_PIN_ENC_RA == 2 && HM_PIN_ENC_RB == 3,
      "external-interrupt encoders are wired to INTn = port bit n");
  EICRA = static_cast<uint8_t>(_BV(ISC00) | _BV(ISC10) | _BV(ISC20) | _BV(ISC30));  // any edge
#if HM_CFG_ENCODER_QUADRATURE
  const uint8_t used = kEncMask;
#else
  const uint8_t used = static_cast<uint8_t>(_BV(HM_PIN_ENC_LA) | _BV(HM_PIN_ENC_RA));
#endif
  EIFR = used;
  EIMSK = static_cast<uint8_t>(EIMSK | used);
#else
#if HM_CFG_ENCODER_QUADRATURE
  HM_PIN_ENC_PCMSK = static_cast<uint8_t>(HM_PIN_ENC_PCMSK | kEncMask);
#else
  HM_PIN_ENC_PCMSK =
      static_cast<uint8_t>(HM_PIN_ENC_PCMSK | _BV(HM_PIN_ENC_LA) | _BV(HM_PIN_ENC_RA));
#endif
  PCIFR = _BV(HM_PIN_ENC_PCIE);
  PCICR = static_cast<uint8_t>(PCICR | _BV(HM_PIN_ENC_PCIE));
#endif
}

}  // namespace avr

namespace hal {

void encoder_read(EncoderCounts* out) {
  const uint8_t sreg = SREG;
  cli();
  out->left = avr::g_left;
  out->right = avr::g_right;
  out->invalid = avr::g_invalid;
  SREG = sreg;
}

}  // namespace hal
}  // namespace hm

#if HM_PIN_ENC_EXTINT
ISR(INT0_vect) {
#else
ISR(HM_PIN_ENC_VECT) {
#endif
  using namespace hm::avr;
  const uint8_t pins = HM_PIN_ENC_PIN;
  const uint8_t l = ab(pins, HM_PIN_ENC_LA, HM_PIN_ENC_LB);
  const uint8_t r = ab(pins, HM_PIN_ENC_RA, HM_PIN_ENC_RB);
#if HM_CFG_ENCODER_QUADRATURE
  const int8_t sl = hm::quad_step(g_prev_left, l);
  const int8_t sr = hm::quad_step(g_prev_right, r);
  if (sl == hm::kQuadInvalid || sr == hm::kQuadInvalid)
    g_invalid = static_cast<uint16_t>(g_invalid + 1u);
  if (sl == 1) g_left = static_cast<uint16_t>(g_left + 1u);
  if (sl == -1) g_left = static_cast<uint16_t>(g_left - 1u);
  if (sr == 1) g_right = static_cast<uint16_t>(g_right + 1u);
  if (sr == -1) g_right = static_cast<uint16_t>(g_right - 1u);
#else
  if (((l ^ g_prev_left) & 2u) != 0) g_left = static_cast<uint16_t>(g_left + 1u);
  if (((r ^ g_prev_right) & 2u) != 0) g_right = static_cast<uint16_t>(g_right + 1u);
#endif
  g_prev_left = l;
  g_prev_right = r;
}

#if HM_PIN_ENC_EXTINT
ISR(INT1_vect, ISR_ALIASOF(INT0_vect));
ISR(INT2_vect, ISR_ALIASOF(INT0_vect));
ISR(INT3_vect, ISR_ALIASOF(INT0_vect));
#endif
