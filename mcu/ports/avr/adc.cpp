// AVR ADC: AVcc reference, clk/128 (125 kHz, 104 us per conversion); the ADC interrupt stores
// each result and starts the next channel, so reads never wait.
#include <avr/interrupt.h>
#include <avr/io.h>

#include "hm/core/assert.hpp"
#include "hm/hal/adc.hpp"
#include "pins.hpp"
#include "port.hpp"

namespace hm {
namespace avr {
namespace {
constexpr uint16_t kAssertAdcChannel = 0x4203;  // HM_ASSERT id: adc_get() channel out of range
constexpr uint8_t kMux[hal::kAdcChannelCount] = {HM_ADC_MUX_LIGHT_LEFT, HM_ADC_MUX_LIGHT_RIGHT,
                                                 HM_ADC_MUX_GROUND};
volatile uint16_t g_value[hal::kAdcChannelCount] = {0, 0, 0};
uint8_t g_current = 0;  // channel being converted (ISR only after init)

void start(uint8_t ch) {
  ADMUX = static_cast<uint8_t>(_BV(REFS0) | (kMux[ch] & 0x07u));
  ADCSRA = static_cast<uint8_t>(_BV(ADEN) | _BV(ADSC) | _BV(ADIE) | _BV(ADPS2) | _BV(ADPS1) |
                                _BV(ADPS0));
}
}  // namespace

void adc_init() {
  uint8_t mask = 0;
  for (uint8_t i = 0; i < hal::kAdcChannelCount; ++i)
    mask = static_cast<uint8_t>(mask | _BV(kMux[i]));
  DIDR0 = mask;  // digital input buffers off on the analog pins
  g_current = 0;
  start(0);
}

}  // namespace avr

namespace hal {

uint16_t adc_get(AdcChannel channel) {
  const uint8_t i = static_cast<uint8_t>(channel);
  HM_ASSERT(avr::kAssertAdcChannel, i < kAdcChannelCount);
  const uint8_t sreg = SREG;
  cli();
  const uint16_t v = avr::g_value[i];
  SREG = sreg;
  return v;
}

}  // namespace hal
}  // namespace hm

ISR(ADC_vect) {
  using namespace hm::avr;
  g_value[g_current] = ADC;
  g_current =
      static_cast<uint8_t>(g_current + 1u >= hm::hal::kAdcChannelCount ? 0 : g_current + 1u);
  start(g_current);
}
