// host_sim binding of every mcu/hal interface onto hm::sim::SimBoard. No physics here: the world
// and the runner read and write the board.
#include <algorithm>

#include "hm/core/assert.hpp"
#include "hm/core/config.hpp"
#include "hm/hal/hal.hpp"
#include "hm/sim/sim_board.hpp"

namespace hm {
namespace hal {

namespace {
sim::SimBoard& board() {
  return sim::SimBoard::instance();
}
// Assert ids of this file.
constexpr uint16_t kAssertSonarIndex = 0x4101;
constexpr uint16_t kAssertNullArg = 0x4102;
constexpr uint16_t kAssertAdcChannel = 0x4103;
}  // namespace

uint32_t time_us() {
  return board().time_us();
}
uint32_t time_ms() {
  return board().time_ms();
}

void sonar_trigger(uint8_t sensor, bool high) {
  HM_ASSERT(kAssertSonarIndex, sensor < HM_CFG_SONAR_COUNT);
  board().set_trigger(sensor, high);
}

bool sonar_take_edge(SonarEdge* out) {
  HM_ASSERT(kAssertNullArg, out != nullptr);
  return board().take_edge(out);
}

uint16_t sonar_dropped_edges() {
  return board().dropped_edges;
}

void encoder_read(EncoderCounts* out) {
  HM_ASSERT(kAssertNullArg, out != nullptr);
  ++board().encoder_reads;
  *out = board().encoders;
}

void motor_set(int16_t left_duty, int16_t right_duty) {
  board().motor_left_duty = std::clamp<int16_t>(left_duty, -kMotorDutyMax, kMotorDutyMax);
  board().motor_right_duty = std::clamp<int16_t>(right_duty, -kMotorDutyMax, kMotorDutyMax);
  ++board().motor_sets;
}

void servo_set(int16_t angle_bam) {
  board().servo_angle_bam = std::clamp<int16_t>(angle_bam, -16384, 16384);
}

uint16_t adc_get(AdcChannel channel) {
  const uint8_t i = static_cast<uint8_t>(channel);
  HM_ASSERT(kAssertAdcChannel, i < kAdcChannelCount);
  return std::min<uint16_t>(board().adc[i], 1023);
}

void uart_init(uint32_t baud) {
  board().uart_baud = baud;
  board().uart_rx.clear();
  board().uart_tx.clear();
}

uint16_t uart_tx_free() {
  const sim::SimBoard& b = board();
  const size_t used = b.uart_tx.size();
  return static_cast<uint16_t>(
      used >= b.uart_tx_capacity ? 0 : std::min<size_t>(b.uart_tx_capacity - used, 65535));
}

UartTxWindow uart_tx_window() {
  // The simulated wire keeps its bytes in a deque; a frame is assembled in this scratch window
  // (larger than any frame, 126 B) and copied there on commit.
  static uint8_t window[256];
  return UartTxWindow{window, sizeof(window) - 1u, 0,
                      std::min<uint16_t>(uart_tx_free(), sizeof(window))};
}

void uart_tx_commit(uint16_t len) {
  const UartTxWindow w = uart_tx_window();
  const uint16_t n = std::min(len, w.free_bytes);
  board().uart_tx.insert(board().uart_tx.end(), w.ring, w.ring + n);
}

uint16_t uart_write(const uint8_t* data, uint16_t len) {
  const uint16_t n = std::min(len, uart_tx_free());
  board().uart_tx.insert(board().uart_tx.end(), data, data + n);
  return n;
}

uint16_t uart_read(uint8_t* out, uint16_t max) {
  std::deque<uint8_t>& rx = board().uart_rx;
  const uint16_t n = static_cast<uint16_t>(std::min<size_t>(max, rx.size()));
  std::copy_n(rx.begin(), n, out);
  rx.erase(rx.begin(), rx.begin() + n);
  return n;
}

uint16_t uart_rx_errors() {
  return board().uart_rx_errors;
}

uint8_t critical_enter() {
  sim::SimBoard& b = board();
  const uint8_t saved =
      static_cast<uint8_t>(b.critical_depth == 0 ? 1 : 0);  // 1 = interrupts were on
  ++b.critical_depth;
  b.critical_max_depth = std::max(b.critical_max_depth, b.critical_depth);
  return saved;
}

void critical_exit(uint8_t saved) {
  sim::SimBoard& b = board();
  // The outermost exit must restore "on" (1), inner exits "off" (0).
  if (b.critical_depth <= 0 || (saved == 1) != (b.critical_depth == 1)) {
    ++b.critical_mismatches;
  }
  if (b.critical_depth > 0) --b.critical_depth;
}

void board_init() {
  board().board_initialised = true;
  uart_init(HM_CFG_UART_BAUD);
}

void watchdog_enable(uint16_t timeout_ms) {
  board().watchdog_enabled = true;
  board().watchdog_timeout_ms = timeout_ms;
  board().watchdog_last_feed_ms = board().time_ms();
}

void watchdog_feed() {
  ++board().watchdog_feeds;
  board().watchdog_last_feed_ms = board().time_ms();
}

uint16_t stack_free_bytes() {
  return board().stack_free_bytes;
}

}  // namespace hal
}  // namespace hm
