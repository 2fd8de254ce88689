/// @file
/// HC-SR04 ultrasonic ranger: echo time to range in fixed point, and a non-blocking per-sensor
/// driver state machine (10 us trigger, timestamped echo edges from hal::sonar_take_edge,
/// timeout, minimum/maximum range, glitch rejection). Time is an argument; the only I/O is
/// hal::sonar_trigger.
///
/// Range accuracy: range_mm_from_echo() equals round(echo_us * c / 2) computed in double, with
/// c = 331.3 + 0.606 T m/s, except within 3.1e-5 mm of a .5 tie (tests/motion/hcsr04_test.cpp).
#pragma once
#include <stdint.h>

#include "hm/core/status.hpp"
#include "hm/hal/sonar.hpp"

namespace hm {

/// Half the speed of sound, as mm per microsecond of echo in Q32 (range per echo microsecond).
struct SoundSpeed {
  uint32_t mm_per_echo_us_q32;
};

/// Speed of sound for air at @p temp_dc (tenths of a degree Celsius, clamped to -400..+850):
/// c = 331.3 + 0.606 T m/s, halved for the round trip. 20.0 C gives 343.42 m/s, 58.24 us per cm.
SoundSpeed sound_speed_from_temp(int16_t temp_dc);

/// Range for an echo of @p echo_us (0..65535, longer is clamped) at speed @p c, rounded to mm.
uint16_t range_mm_from_echo(uint32_t echo_us, SoundSpeed c);

/// Per-sensor limits.
struct Hcsr04Config {
  uint16_t min_range_mm;  ///< shorter readings are Status::BelowMinRange (HC-SR04: 20 mm)
  uint16_t max_range_mm;  ///< longer readings are Status::AboveMaxRange (HC-SR04: 4000 mm)
  uint16_t timeout_us;    ///< no complete echo this long after the trigger fell: Status::NoEcho
  uint16_t holdoff_us;    ///< after a timeout, wait this long (or for the echo to fall) before idle
};

/// Sensible HC-SR04 defaults: 20 mm .. 4000 mm, 30 ms timeout, 40 ms holdoff (the sensor holds
/// its echo high about 38 ms when nothing answers).
constexpr Hcsr04Config kHcsr04Defaults = {20, 4000, 30000, 40000};

/// Limits and speed of sound shared by the drivers of a sonar array (one copy, not one per sensor).
struct Hcsr04Params {
  Hcsr04Config cfg;
  SoundSpeed speed;
};

/// One finished measurement.
struct SonarReading {
  uint32_t fire_us;   ///< when the trigger fell (the burst left)
  uint32_t echo_us;   ///< echo pulse width; 0 for NoEcho
  uint16_t range_mm;  ///< valid only when status is Ok (else the clamped value or 0)
  uint8_t sensor;
  Status status;  ///< Ok, BelowMinRange, AboveMaxRange or NoEcho
};

/// Driver for one sensor (19 bytes on AVR). Typical use: fire(now), then call poll(now, p)
/// frequently and on_edge(e, p) for every edge of this sensor; take() the reading once done().
/// The trigger pulse lasts from fire() to the first poll() at least 10 us later, so its length
/// depends on the poll rate (the sensor only needs >= 10 us); echo timing does not, because the
/// port timestamps the edges.
class Hcsr04 {
 public:
  /// Phase of the measurement.
  enum class Phase : uint8_t {
    Idle = 0,      ///< ready to fire
    Trigger = 1,   ///< trigger pin high, waiting for 10 us to pass
    WaitRise = 2,  ///< trigger fell, waiting for the echo to rise
    WaitFall = 3,  ///< echo high
    Holdoff = 4,   ///< timed out; waiting for the sensor to give up its echo
    Done = 5,      ///< a reading is ready (take())
  };

  Hcsr04() = default;
  /// Binds the driver to hal sensor index @p sensor; goes Idle. The limits and the speed of
  /// sound (Hcsr04Params, shared by all sensors) are passed to poll() and on_edge().
  void init(uint8_t sensor);

  /// Raises the trigger pin at @p now_us. Returns Status::Busy (and does nothing) unless Idle.
  Status fire(uint32_t now_us);
  /// Advances time to @p now_us: ends the trigger pulse once 10 us have passed, detects timeouts.
  void poll(uint32_t now_us, const Hcsr04Params& p);
  /// Feeds an echo edge of this sensor. Edges that do not fit the phase are counted as glitches
  /// and ignored: an edge while idle or before the trigger fell, a falling edge before a rising
  /// one. A second rising edge restarts the echo (counted as a glitch).
  void on_edge(const hal::SonarEdge& e, const Hcsr04Params& p);

  Phase phase() const { return phase_; }
  bool done() const { return phase_ == Phase::Done; }
  /// Moves the finished reading into @p out and goes Idle. Returns false when not done().
  bool take(SonarReading* out);
  /// Rejected edges since init() (wraps).
  uint16_t glitches() const { return glitches_; }

 private:
  void finish(Status s, uint32_t echo_us, const Hcsr04Params& p);
  uint32_t t0_us_ = 0;    // trigger rise (Trigger) or trigger fall (later phases)
  uint32_t rise_us_ = 0;  // echo rise
  uint32_t echo_us_ = 0;  // finished echo width (0 for NoEcho)
  uint16_t range_mm_ = 0;
  uint16_t glitches_ = 0;
  uint8_t sensor_ = 0;
  Status status_ = Status::NoEcho;
  Phase phase_ = Phase::Idle;
};

}  // namespace hm
