// AVR sonar capture: trigger pins on one port; echo pins on one pin-change interrupt group. The
// ISR stamps each change with the Timer1 time base and queues it (HM_CFG_SONAR_EDGE_QUEUE
// entries shared by all sensors); the core takes edges with interrupts briefly off.
#include <avr/interrupt.h>
#include <avr/io.h>

#include "hm/core/assert.hpp"
#include "hm/core/config.hpp"
#include "hm/hal/sonar.hpp"
#include "pins.hpp"
#include "port.hpp"

static_assert(HM_CFG_SONAR_COUNT >= 1 && HM_CFG_SONAR_COUNT <= HM_PIN_SONAR_MAX,
              "the board's pin map cannot wire HM_CFG_SONAR_COUNT sonars");
static_assert(HM_CFG_SONAR_EDGE_QUEUE >= 2 && HM_CFG_SONAR_EDGE_QUEUE <= 128, "edge queue size");

namespace hm {
namespace avr {
namespace {
constexpr uint16_t kAssertSonarIndex = 0x4201;
constexpr uint8_t kEchoMask =
    static_cast<uint8_t>(((1u << HM_CFG_SONAR_COUNT) - 1u) << HM_PIN_ECHO_FIRST_BIT);

hal::SonarEdge g_edges[HM_CFG_SONAR_EDGE_QUEUE];
volatile uint8_t g_head = 0;   // next to take
volatile uint8_t g_count = 0;  // queued
volatile uint16_t g_dropped = 0;
uint8_t g_echo_last = 0;  // echo pins at the last interrupt (ISR only)
}  // namespace

void sonar_init() {
  uint8_t trig = 0;
  for (uint8_t i = 0; i < HM_CFG_SONAR_COUNT; ++i)
    trig = static_cast<uint8_t>(trig | HM_PIN_TRIG_MASK(i));
  HM_PIN_TRIG_PORT = static_cast<uint8_t>(HM_PIN_TRIG_PORT & ~trig);
  HM_PIN_TRIG_DDR = static_cast<uint8_t>(HM_PIN_TRIG_DDR | trig);
  HM_PIN_ECHO_DDR = static_cast<uint8_t>(HM_PIN_ECHO_DDR & ~kEchoMask);
  HM_PIN_ECHO_PORT =
      static_cast<uint8_t>(HM_PIN_ECHO_PORT & ~kEchoMask);  // no pull-ups: driven by the sensor
  g_echo_last = static_cast<uint8_t>(HM_PIN_ECHO_PIN & kEchoMask);
  HM_PIN_ECHO_PCMSK = static_cast<uint8_t>(HM_PIN_ECHO_PCMSK | kEchoMask);
  PCIFR = _BV(HM_PIN_ECHO_PCIE);
  PCICR = static_cast<uint8_t>(PCICR | _BV(HM_PIN_ECHO_PCIE));
}

}  // namespace avr

namespace hal {

void sonar_trigger(uint8_t sensor, bool high) {
  HM_ASSERT(avr::kAssertSonarIndex, sensor < HM_CFG_SONAR_COUNT);
  const uint8_t m = HM_PIN_TRIG_MASK(sensor);
  const uint8_t sreg = SREG;
  cli();  // the port may be shared with other outputs changed in interrupts
  if (high) {
    HM_PIN_TRIG_PORT = static_cast<uint8_t>(HM_PIN_TRIG_PORT | m);
  } else {
    HM_PIN_TRIG_PORT = static_cast<uint8_t>(HM_PIN_TRIG_PORT & ~m);
  }
  SREG = sreg;
}

bool sonar_take_edge(SonarEdge* out) {
  const uint8_t sreg = SREG;
  cli();
  const bool any = avr::g_count != 0;
  if (any) {
    *out = avr::g_edges[avr::g_head];
    avr::g_head = static_cast<uint8_t>((avr::g_head + 1u) % HM_CFG_SONAR_EDGE_QUEUE);
    avr::g_count = static_cast<uint8_t>(avr::g_count - 1u);
  }
  SREG = sreg;
  return any;
}

uint16_t sonar_dropped_edges() {
  const uint8_t sreg = SREG;
  cli();
  const uint16_t d = avr::g_dropped;
  SREG = sreg;
  return d;
}

}  // namespace hal
}  // namespace hm

ISR(HM_PIN_ECHO_VECT) {
  using namespace hm::avr;
  const uint32_t t_us = time_us_isr();
  const uint8_t now = static_cast<uint8_t>(HM_PIN_ECHO_PIN & kEchoMask);
  uint8_t changed = static_cast<uint8_t>(now ^ g_echo_last);
  g_echo_last = now;
  for (uint8_t i = 0; changed != 0 && i < HM_CFG_SONAR_COUNT; ++i) {
    const uint8_t m = static_cast<uint8_t>(1u << (i + HM_PIN_ECHO_FIRST_BIT));
    if ((changed & m) == 0) continue;
    changed = static_cast<uint8_t>(changed & ~m);
    if (g_count >= HM_CFG_SONAR_EDGE_QUEUE) {
      if (g_dropped != 0xFFFFu) g_dropped = static_cast<uint16_t>(g_dropped + 1u);
      continue;
    }
    hm::hal::SonarEdge& e = g_edges[(g_head + g_count) % HM_CFG_SONAR_EDGE_QUEUE];
    e.t_us = t_us;
    e.sensor = i;
    e.level = static_cast<uint8_t>((now & m) != 0 ? 1 : 0);
    g_count = static_cast<uint8_t>(g_count + 1u);
  }
}
