/// @file
/// The simulated board behind host_sim's binding of the mcu/hal interfaces. The runner, the world
/// model (host_sim/world) and tests drive it: they own time, inject echo edges, write encoder
/// counters and ADC values, feed UART bytes, and read back motor duties, trigger pulses, the servo,
/// UART output and watchdog activity. It holds no physics. One instance per process
/// (SimBoard::instance()); call reset() between tests.
#pragma once
#include <cstdint>
#include <deque>
#include <functional>
#include <vector>

#include "hm/hal/adc.hpp"
#include "hm/hal/encoder.hpp"
#include "hm/hal/sonar.hpp"

namespace hm {
namespace sim {

/// One trigger pulse seen on a sonar trigger pin.
struct TriggerPulse {
  uint8_t sensor;
  uint32_t rise_us;  ///< time_us when the pin went high
  uint32_t fall_us;  ///< time_us when it went low (the sensor fires here); == rise_us while high
  bool complete;     ///< false while the pin is still high
};

/// State of the simulated board; members are read and written by the simulation, the hal
/// functions (host_sim/hal/*.cpp) act on it.
class SimBoard {
 public:
  /// The process-wide board.
  static SimBoard& instance();

  /// Back to power-on state: time 0, queues empty, counters 0, callbacks cleared.
  void reset();

  // --- time ---------------------------------------------------------------------------------
  /// Sets the current time (us, wrapping). The hal's time_us() returns it; time_ms() = time_us/1000
  /// extended over wraps.
  void set_time_us(uint32_t t_us);
  /// Advances time by @p dt_us.
  void advance_us(uint32_t dt_us);
  uint32_t time_us() const { return time_us_; }
  uint32_t time_ms() const { return static_cast<uint32_t>(total_us_ / 1000u); }

  // --- sonar --------------------------------------------------------------------------------
  /// Queues an echo pin change of @p sensor at @p t_us (level 1 rising, 0 falling). It becomes
  /// visible to hal::sonar_take_edge() once time_us() has reached t_us; edges come out in time
  /// order (ties in injection order).
  void inject_edge(uint8_t sensor, uint32_t t_us, uint8_t level);
  /// Convenience: a rising edge at @p rise_us and a falling edge @p width_us later.
  void inject_echo(uint8_t sensor, uint32_t rise_us, uint32_t width_us);
  /// Edges injected but not yet taken by the firmware (pending or visible).
  size_t pending_edges() const { return edges_.size(); }
  /// Every trigger pulse since reset(), in order (or the most recent ones, see below).
  const std::vector<TriggerPulse>& triggers() const { return triggers_; }
  /// Keeps only about the last @p pulses trigger pulses (0 = all, the default; reset() keeps the
  /// setting). Long runs set a limit: the log is for tests, and would otherwise grow by ~80
  /// pulses per simulated second.
  void set_trigger_log_limit(size_t pulses) { trigger_log_limit_ = pulses; }
  /// True while the trigger pin of @p sensor is high.
  bool trigger_high(uint8_t sensor) const;
  /// Called when a trigger pin falls (the moment an HC-SR04 starts its burst): the world answers
  /// with inject_echo(). Arguments: sensor, fall time in us.
  std::function<void(uint8_t, uint32_t)> on_trigger_fall;
  /// Value sonar_dropped_edges() returns.
  uint16_t dropped_edges = 0;

  // --- encoders -----------------------------------------------------------------------------
  /// Raw 16-bit counters as the port would hold them (the world writes them; wrapping is the
  /// firmware's business). For single-channel encoders write edge counts (only increasing).
  hal::EncoderCounts encoders{0, 0, 0};
  /// Adds signed counts to the counters (wrapping mod 2^16).
  void add_encoder_counts(int32_t d_left, int32_t d_right);
  /// Number of hal::encoder_read() calls.
  uint32_t encoder_reads = 0;

  // --- motors, servo ------------------------------------------------------------------------
  /// Last duties passed to hal::motor_set (already clamped to +-kMotorDutyMax).
  int16_t motor_left_duty = 0;
  int16_t motor_right_duty = 0;
  /// Number of hal::motor_set() calls.
  uint32_t motor_sets = 0;
  /// Last (clamped) hal::servo_set() angle, signed bam from straight ahead.
  int16_t servo_angle_bam = 0;

  // --- ADC ----------------------------------------------------------------------------------
  /// Value hal::adc_get() returns per channel (0..1023; larger values are clamped on read).
  uint16_t adc[hal::kAdcChannelCount] = {0, 0, 0};
  void set_adc(hal::AdcChannel ch, uint16_t value) { adc[static_cast<uint8_t>(ch)] = value; }

  // --- UART ---------------------------------------------------------------------------------
  /// Bytes waiting for hal::uart_read() (the bridge writes here).
  std::deque<uint8_t> uart_rx;
  /// Bytes the firmware wrote with hal::uart_write() and the simulated wire has not yet taken.
  std::deque<uint8_t> uart_tx;
  /// Capacity of the firmware-side tx buffer: uart_write() accepts at most this minus
  /// uart_tx.size() bytes (models back-pressure; default HM_CFG_UART_TX_BYTES).
  size_t uart_tx_capacity;
  /// Baud rate of the last hal::uart_init().
  uint32_t uart_baud = 0;
  /// Value uart_rx_errors() returns.
  uint16_t uart_rx_errors = 0;
  /// Appends bytes to uart_rx.
  void push_rx(const uint8_t* data, size_t len);
  /// Removes and returns everything in uart_tx.
  std::vector<uint8_t> take_tx();

  // --- system -------------------------------------------------------------------------------
  bool board_initialised = false;
  bool watchdog_enabled = false;
  uint16_t watchdog_timeout_ms = 0;
  uint32_t watchdog_feeds = 0;
  /// time_ms() of the last watchdog_feed() (or of watchdog_enable()).
  uint32_t watchdog_last_feed_ms = 0;
  /// True when the watchdog is enabled and more than its timeout has passed since the last feed.
  bool watchdog_expired() const;
  /// Value hal::stack_free_bytes() returns.
  uint16_t stack_free_bytes = 4096;

  // --- critical sections --------------------------------------------------------------------
  /// Current nesting depth of critical sections (0 = interrupts on).
  int critical_depth = 0;
  /// Deepest nesting seen.
  int critical_max_depth = 0;
  /// critical_exit() calls with a saved state that does not match the nesting (a bug).
  uint32_t critical_mismatches = 0;

  /// Used by the hal binding: next visible edge, if any.
  bool take_edge(hal::SonarEdge* out);
  /// Used by the hal binding: trigger pin change.
  void set_trigger(uint8_t sensor, bool high);

 private:
  SimBoard();
  struct PendingEdge {
    hal::SonarEdge edge;
    uint64_t seq;
  };
  uint32_t time_us_ = 0;
  uint64_t total_us_ = 0;
  uint64_t seq_ = 0;
  std::vector<PendingEdge> edges_;
  std::vector<TriggerPulse> triggers_;
  size_t trigger_log_limit_ = 0;
  std::vector<int> open_trigger_;  // index into triggers_ per sensor, -1 when low
};

}  // namespace sim
}  // namespace hm
