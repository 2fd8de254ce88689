// The self-test state machine alone (mcu/core/self_test): phase order and timing, the per-sonar
// figures, the sonar phase's time limit for a sonar that never reports, both encoders over each
// wheel's run (wrap-safe), the analog inputs' range, abort.
#include <gtest/gtest.h>

#include "hm/core/self_test.hpp"

namespace hm {
namespace {

constexpr SelfTestConfig kCfg = {3, 500, 100, 200, 100};  // 3 pings, 0.5 s limit, 0.2 + 0.1 s runs

TEST(SelfTest, PhasesRunInOrderAndEachWheelIsDrivenAlone) {
  SelfTestWith<2> t(kCfg);
  EXPECT_FALSE(t.running());
  const uint16_t adc[3] = {100, 0, 1023};
  t.start(1000);
  EXPECT_EQ(t.phase(), SelfTestPhase::Sonars);
  for (int i = 0; i < 3; ++i) {
    t.on_reading(0, Status::Ok, static_cast<uint16_t>(800 + 10 * i));
    t.on_reading(1, Status::NoEcho, 0);
  }
  t.on_reading(5, Status::Ok, 100);  // not a sonar of this board: ignored
  WheelCounts enc{65530, -7};        // totals near a 16-bit wrap
  MotorCmd m = t.step(1020, enc, adc);
  EXPECT_EQ(t.phase(), SelfTestPhase::DriveLeft);  // every sonar has its 3 pings
  uint32_t now = 1020;
  int left_alone = m.left_duty == kCfg.wheel_duty && m.right_duty == 0 ? 1 : 0, right_alone = 0;
  while (t.running() && now < 5000) {
    now += 20;
    enc.left += m.left_duty / 20;    // the wheels follow their duties
    enc.right -= m.right_duty / 20;  // the right encoder counts backwards
    m = t.step(now, enc, adc);
    left_alone += m.left_duty == kCfg.wheel_duty && m.right_duty == 0;
    right_alone += m.right_duty == kCfg.wheel_duty && m.left_duty == 0;
    EXPECT_FALSE(m.left_duty != 0 && m.right_duty != 0);
  }
  EXPECT_EQ(t.phase(), SelfTestPhase::Done);
  EXPECT_EQ(left_alone, 200 / 20);
  EXPECT_EQ(right_alone, 200 / 20);
  EXPECT_EQ(t.run(0).left_counts, 50);  // 10 ticks x 5, across the wrap
  EXPECT_EQ(t.run(0).right_counts, 0);
  EXPECT_EQ(t.run(1).left_counts, 0);
  EXPECT_EQ(t.run(1).right_counts, -50);
  EXPECT_EQ(t.sonar(0).pings, 3);
  EXPECT_EQ(t.sonar(0).echoes, 3);
  EXPECT_EQ(t.sonar(0).min_mm, 800);
  EXPECT_EQ(t.sonar(0).max_mm, 820);
  EXPECT_EQ(t.sonar(1).echoes, 0);
  EXPECT_EQ(t.adc_min_counts(0), 100u);
  EXPECT_EQ(t.adc_max_counts(2), 1020u);
  EXPECT_EQ(t.step(now + 20, enc, adc).left_duty, 0);  // Done: motors off
}

TEST(SelfTest, ASonarThatNeverReportsEndsTheSonarPhaseAtItsLimit) {
  SelfTestWith<2> t(kCfg);
  const uint16_t adc[3] = {0, 0, 0};
  t.start(0);
  for (int i = 0; i < 5; ++i) t.on_reading(0, Status::Ok, 500);  // sonar 1 never fires
  EXPECT_EQ(t.step(400, WheelCounts{0, 0}, adc).left_duty, 0);
  EXPECT_EQ(t.phase(), SelfTestPhase::Sonars);
  EXPECT_EQ(t.step(500, WheelCounts{0, 0}, adc).left_duty, kCfg.wheel_duty);
  EXPECT_EQ(t.phase(), SelfTestPhase::DriveLeft);
  EXPECT_EQ(t.sonar(1).pings, 0);    // the bridge reports it as never fired
  t.on_reading(1, Status::Ok, 500);  // readings outside the sonar phase are not counted
  EXPECT_EQ(t.sonar(1).pings, 0);
  t.abort();
  EXPECT_FALSE(t.running());
  EXPECT_EQ(t.step(520, WheelCounts{0, 0}, adc).left_duty, 0);
}

}  // namespace
}  // namespace hm
