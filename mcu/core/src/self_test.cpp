// HM_ASSERT ids of this module: 0x0B01 no sonar storage.
#include "hm/core/self_test.hpp"

#include "hm/core/assert.hpp"

namespace hm {

namespace {

constexpr uint16_t kAssertNoStorage = 0x0B01;

}  // namespace

SelfTest::SelfTest(SelfTestConfig cfg, SelfTestSonarStats* sonars, uint8_t sonar_count)
    : cfg_(cfg),
      sonars_(sonars),
      count_(sonar_count),
      phase_(SelfTestPhase::Off),
      phase_ms_(0),
      mark_{0, 0},
      runs_{{0, 0}, {0, 0}},
      adc_min_{0, 0, 0},
      adc_max_{0, 0, 0},
      adc_seen_(false) {
  HM_ASSERT(kAssertNoStorage, sonars != nullptr && sonar_count >= 1);
  for (uint8_t i = 0; i < count_; ++i) sonars_[i] = SelfTestSonarStats{0, 0, 0xFFFFu, 0};
}

void SelfTest::start(uint32_t now_ms) {
  for (uint8_t i = 0; i < count_; ++i) sonars_[i] = SelfTestSonarStats{0, 0, 0xFFFFu, 0};
  runs_[0] = SelfTestRun{0, 0};
  runs_[1] = SelfTestRun{0, 0};
  for (uint8_t c = 0; c < kAdcInputs; ++c) {
    adc_min_[c] = 0;
    adc_max_[c] = 0;
  }
  adc_seen_ = false;
  phase_ = SelfTestPhase::Sonars;
  phase_ms_ = static_cast<uint16_t>(now_ms);
  mark_ = WheelCounts{0, 0};
}

void SelfTest::on_reading(uint8_t sensor, Status status, uint16_t range_mm) {
  if (phase_ != SelfTestPhase::Sonars || sensor >= count_) return;
  SelfTestSonarStats& s = sonars_[sensor];
  if (s.pings != 0xFFu) ++s.pings;
  if (status != Status::Ok) return;
  if (s.echoes != 0xFFu) ++s.echoes;
  if (range_mm < s.min_mm) s.min_mm = range_mm;
  if (range_mm > s.max_mm) s.max_mm = range_mm;
}

bool SelfTest::sonars_done(uint16_t in_phase_ms) const {
  if (in_phase_ms >= cfg_.sonar_max_ms) return true;
  for (uint8_t i = 0; i < count_; ++i) {
    if (sonars_[i].pings < cfg_.pings) return false;
  }
  return true;
}

void SelfTest::enter(SelfTestPhase p, uint32_t now_ms, const WheelCounts& enc) {
  if (p == SelfTestPhase::DriveRight || p == SelfTestPhase::Done) {
    // The run that just settled: counts since its drive began (wrap-safe differences).
    SelfTestRun& r = runs_[p == SelfTestPhase::Done ? 1 : 0];
    r.left_counts =
        static_cast<int16_t>(static_cast<uint16_t>(enc.left) - static_cast<uint16_t>(mark_.left));
    r.right_counts =
        static_cast<int16_t>(static_cast<uint16_t>(enc.right) - static_cast<uint16_t>(mark_.right));
  }
  if (p == SelfTestPhase::DriveLeft || p == SelfTestPhase::DriveRight) mark_ = enc;
  phase_ = p;
  phase_ms_ = static_cast<uint16_t>(now_ms);
}

MotorCmd SelfTest::step(uint32_t now_ms, const WheelCounts& enc, const uint16_t* adc_counts) {
  if (!running()) return MotorCmd{0, 0};
  for (uint8_t c = 0; c < kAdcInputs; ++c) {
    const uint8_t v = static_cast<uint8_t>((adc_counts[c] > 1023u ? 1023u : adc_counts[c]) >> 2);
    if (!adc_seen_ || v < adc_min_[c]) adc_min_[c] = v;
    if (!adc_seen_ || v > adc_max_[c]) adc_max_[c] = v;
  }
  adc_seen_ = true;

  const uint16_t in_phase_ms = static_cast<uint16_t>(static_cast<uint16_t>(now_ms) - phase_ms_);
  switch (phase_) {
    case SelfTestPhase::Sonars:
      if (sonars_done(in_phase_ms)) enter(SelfTestPhase::DriveLeft, now_ms, enc);
      break;
    case SelfTestPhase::DriveLeft:
      if (in_phase_ms >= cfg_.drive_ms) enter(SelfTestPhase::SettleLeft, now_ms, enc);
      break;
    case SelfTestPhase::SettleLeft:
      if (in_phase_ms >= cfg_.settle_ms) enter(SelfTestPhase::DriveRight, now_ms, enc);
      break;
    case SelfTestPhase::DriveRight:
      if (in_phase_ms >= cfg_.drive_ms) enter(SelfTestPhase::SettleRight, now_ms, enc);
      break;
    case SelfTestPhase::SettleRight:
      if (in_phase_ms >= cfg_.settle_ms) enter(SelfTestPhase::Done, now_ms, enc);
      break;
    case SelfTestPhase::Off:
    case SelfTestPhase::Done:
      break;
  }
  if (phase_ == SelfTestPhase::DriveLeft) return MotorCmd{cfg_.wheel_duty, 0};
  if (phase_ == SelfTestPhase::DriveRight) return MotorCmd{0, cfg_.wheel_duty};
  return MotorCmd{0, 0};
}

}  // namespace hm
