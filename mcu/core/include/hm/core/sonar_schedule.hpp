/// @file
/// Firing schedule for the sonars: a ring of N fixed HC-SR04s (default 8 at 45 deg), fired in
/// slots of sensors that are at least `gap` ring positions apart (e.g. opposite pairs), one slot
/// at a time with a quiet gap between slots; or one sonar on a servo that sweeps back and forth
/// (the HandyBoard lab's setup). Non-blocking: poll() does a little work and returns.
#pragma once
#include <stdint.h>

#include "hm/core/config.hpp"
#include "hm/core/hcsr04.hpp"

namespace hm {

/// Schedule parameters.
struct SonarScheduleConfig {
  uint8_t
      count;  ///< sensors in use, 1..HM_CFG_SONAR_COUNT (ring: sensor i points i*360/count deg CCW)
  uint8_t gap;  ///< sensors fired together are at least this many ring positions apart, >= 1
  uint8_t max_together;   ///< at most this many sensors per slot, >= 1
  uint16_t settle_us;     ///< quiet time between the end of one slot and the next firing
  bool sweep;             ///< true: sensor 0 on the servo, stepping between the sweep limits
  int16_t sweep_min_bam;  ///< sweep limits relative to straight ahead (signed bam, CCW positive)
  int16_t sweep_max_bam;
  uint16_t sweep_step_bam;   ///< servo step between readings, >= 1
  uint16_t servo_settle_us;  ///< wait after a servo step before firing
};

/// Ring of HM_CFG_SONAR_COUNT sonars, opposite pairs (gap 2), 10 ms between slots.
constexpr SonarScheduleConfig kRingScheduleDefaults = {
    HM_CFG_SONAR_COUNT, 2, 2, 10000, false, 0, 0, 1, 0};
/// Servo sweep over -90..+90 deg in 15 deg steps, 30 ms servo settle.
constexpr SonarScheduleConfig kSweepScheduleDefaults = {1,      1,     1,    10000, true,
                                                        -16384, 16384, 2731, 30000};

/// A finished reading with the direction it was taken in.
struct BearingReading {
  SonarReading reading;
  int16_t bearing_bam;  ///< sensor direction relative to the robot's heading (signed bam, CCW)
};

/// Drives all sonar drivers, the edge queue of the HAL and the sweep servo.
class SonarScheduler {
 public:
  /// Readings kept until take() (at most max_together finish per poll(), and never more than the
  /// sensors wired: take them after each poll()); the oldest is dropped (counted) when it is full.
  /// One slot per sensor up to 4: a single sonar (the Uno's sweep) needs one, 14 B per slot.
  static constexpr uint8_t kQueue = HM_CFG_SONAR_COUNT < 4 ? HM_CFG_SONAR_COUNT : 4;
  static_assert(kQueue >= 1, "a reading slot");

  SonarScheduler() = default;
  /// Sets up the drivers and the slot plan. Returns Status::Invalid (scheduler stays stopped)
  /// when @p sched is out of range. Points the servo at the first sweep angle in sweep mode.
  Status init(const SonarScheduleConfig& sched, const Hcsr04Config& sensor, SoundSpeed c,
              uint32_t now_us);
  /// Temperature change for every sensor.
  void set_sound_speed(SoundSpeed c);

  /// Takes queued echo edges from the HAL, advances every driver, queues finished readings and
  /// fires the next slot when due. Call every <= 1 ms for accurate trigger pulses and timeouts
  /// (edge timestamps come from the port, so ranges do not depend on the call rate).
  void poll(uint32_t now_us);
  /// Oldest finished reading into @p out; false when none.
  bool take(BearingReading* out);

  /// Sensors fired together per slot and the number of slots per cycle.
  uint8_t per_slot() const { return per_slot_; }
  uint8_t slots() const { return slots_; }
  /// Sensor @p j (0..per_slot()-1) of slot @p s (0..slots()-1).
  uint8_t slot_sensor(uint8_t s, uint8_t j) const;
  /// Completed cycles (every slot once; in sweep mode one end-to-end pass).
  uint16_t cycles() const { return cycles_; }
  /// Edges rejected by the drivers or for sensors not in use (wraps).
  uint16_t glitches() const;
  /// Readings dropped because the queue was full (wraps).
  uint16_t dropped() const { return dropped_; }

 private:
  void fire_slot(uint32_t now_us);
  void push(const SonarReading& r, int16_t bearing_bam);
  Hcsr04Params params_{};  // set by init()
  Hcsr04 sensors_[HM_CFG_SONAR_COUNT];
  BearingReading queue_[kQueue];
  SonarScheduleConfig cfg_{};
  uint32_t quiet_since_us_ = 0;
  uint16_t cycles_ = 0;
  uint16_t dropped_ = 0;
  uint16_t stray_edges_ = 0;
  int16_t angle_bam_ = 0;  // sweep: current servo angle
  int16_t fired_angle_bam_ = 0;
  int8_t sweep_dir_ = 1;
  uint8_t q_head_ = 0;
  uint8_t q_count_ = 0;
  uint8_t per_slot_ = 0;
  uint8_t slots_ = 0;
  uint8_t stride_ = 1;
  uint8_t slot_ = 0;    // index in the firing order
  uint8_t active_ = 0;  // sensors of the current slot still measuring
  bool running_ = false;
};

}  // namespace hm
