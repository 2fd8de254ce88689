/// @file
/// The board self-test that `handymap-bridge --check` asks for (RobotMode::SelfTest): with the
/// motors off it collects a number of readings from every sonar; then it drives the left wheel
/// alone forward, stops it and lets it settle, then the same with the right wheel, recording
/// both encoders' counts over each run; over the whole test it keeps the lowest and highest
/// reading of each analog input (light and ground sensors). It judges nothing: the bridge does,
/// with the board's pin names for its hints.
///
/// Pure logic: time, encoder totals, readings and ADC values come in as arguments, motor duties
/// go out. The per-sonar statistics live in storage the caller owns (SelfTestSonars<N>).
#pragma once
#include <stdint.h>

#include "hm/core/arbiter.hpp"
#include "hm/core/encoder.hpp"
#include "hm/core/status.hpp"

namespace hm {

/// Self-test timing and drive.
struct SelfTestConfig {
  uint8_t pings;          ///< readings per sonar that end the sonar phase, 1..255
  uint16_t sonar_max_ms;  ///< the sonar phase ends after this long even when a sonar is silent
  int16_t wheel_duty;     ///< duty of the driven wheel, 1..kMotorDutyMax
  uint16_t drive_ms;      ///< each wheel is driven this long, then stopped ...
  uint16_t settle_ms;     ///< ... this long before the next phase (coasting counts are included)
};

/// 20 pings per sonar (at most 8 s); each wheel driven 600 ms at 160/255, then 800 ms still (the
/// wheel stops; the bridge reads the still sonars to see which way the robot turned).
constexpr SelfTestConfig kSelfTestDefaults = {20, 8000, 160, 600, 800};

/// One sonar's figures of the sonar phase.
struct SelfTestSonarStats {
  uint8_t pings;    ///< readings counted (any status), saturating at 255
  uint8_t echoes;   ///< ... with status Ok
  uint16_t min_mm;  ///< shortest Ok range, 0xFFFF while echoes == 0
  uint16_t max_mm;  ///< longest Ok range, 0 while echoes == 0
};

/// Phases in order; Done once the test is over (until the next start()).
enum class SelfTestPhase : uint8_t {
  Off = 0,
  Sonars = 1,
  DriveLeft = 2,
  SettleLeft = 3,
  DriveRight = 4,
  SettleRight = 5,
  Done = 6,
};

/// Both encoders' counts over one wheel's run (drive + settle), modulo 2^16 (a run of a second
/// has a few hundred at most).
struct SelfTestRun {
  int16_t left_counts;
  int16_t right_counts;
};

/// The self-test state machine (a view on caller-owned sonar statistics).
class SelfTest {
 public:
  /// Analog inputs sampled (light left, light right, ground; hal::AdcChannel order).
  static constexpr uint8_t kAdcInputs = 3;

  /// @p sonars: storage for @p sonar_count (>= 1) entries, owned by the caller and outliving the
  /// test. @p cfg is copied (timings up to 65 s). Off until start().
  SelfTest(SelfTestConfig cfg, SelfTestSonarStats* sonars, uint8_t sonar_count);

  /// (Re)starts the test at @p now_ms (ms): every figure cleared, sonar phase, motors off.
  void start(uint32_t now_ms);
  /// Ends the test at once (the link went silent): phase Off, motors off, no report due.
  void abort() { phase_ = SelfTestPhase::Off; }

  /// Counts one finished reading of physical sonar @p sensor (readings of a sensor >= the count
  /// and readings outside the sonar phase are ignored).
  void on_reading(uint8_t sensor, Status status, uint16_t range_mm);

  /// Advances the test at @p now_ms with the encoders' signed totals @p enc (counts since any
  /// fixed baseline) and the latest 10-bit conversions @p adc_counts[kAdcInputs]. Returns the
  /// motor command of this phase (zero outside the wheel-drive phases). Call every control tick.
  MotorCmd step(uint32_t now_ms, const WheelCounts& enc, const uint16_t* adc_counts);

  SelfTestPhase phase() const { return phase_; }
  /// True while the test runs (between start() and Done / abort()).
  bool running() const { return phase_ != SelfTestPhase::Off && phase_ != SelfTestPhase::Done; }
  uint8_t sonar_count() const { return count_; }
  /// Figures of sonar @p i (< sonar_count()).
  const SelfTestSonarStats& sonar(uint8_t i) const { return sonars_[i]; }
  /// Counts of the left wheel's run (@p wheel 0) or the right's (1).
  SelfTestRun run(uint8_t wheel) const { return runs_[wheel & 1u]; }
  /// Lowest / highest 10-bit conversion of input @p ch (< kAdcInputs) seen while running, in
  /// steps of 4 counts (the low two bits are dropped to keep 1 byte each); 0 / 0 before any.
  uint16_t adc_min_counts(uint8_t ch) const { return static_cast<uint16_t>(adc_min_[ch] << 2); }
  uint16_t adc_max_counts(uint8_t ch) const { return static_cast<uint16_t>(adc_max_[ch] << 2); }

 private:
  void enter(SelfTestPhase p, uint32_t now_ms, const WheelCounts& enc);
  bool sonars_done(uint16_t in_phase_ms) const;

  SelfTestConfig cfg_;
  SelfTestSonarStats* sonars_;
  uint8_t count_;
  SelfTestPhase phase_;
  uint16_t phase_ms_;  // low 16 bits of now_ms at the start of the phase (phases < 65 s)
  WheelCounts mark_;   // encoder totals at the start of the current wheel's run
  SelfTestRun runs_[2];
  uint8_t adc_min_[kAdcInputs];
  uint8_t adc_max_[kAdcInputs];
  bool adc_seen_;
};

/// Owner of the statistics of @p N sonars plus the test working on them.
template <uint8_t N>
class SelfTestWith : public SelfTest {
 public:
  explicit SelfTestWith(SelfTestConfig cfg) : SelfTest(cfg, storage_, N) {}
  SelfTestWith(const SelfTestWith&) = delete;
  SelfTestWith& operator=(const SelfTestWith&) = delete;

 private:
  SelfTestSonarStats storage_[N];
};

}  // namespace hm
