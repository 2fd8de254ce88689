// HC-SR04 driver (hm/core/hcsr04.hpp) against a double-precision reference, driven through the
// simulated HAL (trigger pulses recorded, echo edges injected with timestamps).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "hm/core/hcsr04.hpp"
#include "hm/hal/sonar.hpp"
#include "hm/sim/sim_board.hpp"

namespace {

using hm::Hcsr04;
using hm::sim::SimBoard;

double reference_range_mm(double echo_us, double temp_c) {
  const double c_m_s = 331.3 + 0.606 * temp_c;
  return echo_us * c_m_s * 1e-3 / 2.0;  // m/s == mm/ms; 1e-3 turns it into mm/us
}

TEST(Hcsr04Range, EqualsRoundedDoubleReferenceForEveryEchoAtSeveralTemperatures) {
  const int16_t temps_dc[] = {-400, -100, 0, 200, 355, 850};
  for (int16_t t : temps_dc) {
    const hm::SoundSpeed c = hm::sound_speed_from_temp(t);
    int mismatches = 0;
    for (uint32_t echo = 0; echo <= 38000; ++echo) {
      const double exact = reference_range_mm(echo, t / 10.0);
      const long expected = std::lround(exact);
      const uint16_t got = hm::range_mm_from_echo(echo, c);
      if (got != expected) {
        // Allowed only at a near-tie of .5 (the documented 3.1e-5 mm error bound).
        ASSERT_LT(std::fabs(std::fabs(exact - std::floor(exact)) - 0.5), 4e-5)
            << "T " << t << " echo " << echo << " got " << got << " exact " << exact;
        ++mismatches;
      }
    }
    EXPECT_LE(mismatches, 2) << "T " << t;
  }
}

TEST(Hcsr04Range, TwentyDegreesIs58Point24UsPerCm) {
  const hm::SoundSpeed c = hm::sound_speed_from_temp(200);
  EXPECT_EQ(hm::range_mm_from_echo(5824, c), 1000);  // 5824 us * 0.17171 mm/us = 1000.0 mm
  EXPECT_EQ(hm::range_mm_from_echo(58, c), 10);
  EXPECT_EQ(hm::range_mm_from_echo(100000, c), hm::range_mm_from_echo(65535, c));  // clamped
}

class Hcsr04Driver : public ::testing::Test {
 protected:
  void SetUp() override {
    SimBoard::instance().reset();
    params_ = hm::Hcsr04Params{hm::kHcsr04Defaults, hm::sound_speed_from_temp(200)};
    drv_.init(3);
  }
  // Advances the sim clock to t_us in 20 us steps, feeding edges and polling like the scheduler.
  void run_until(uint32_t t_us) {
    SimBoard& b = SimBoard::instance();
    while (static_cast<int32_t>(t_us - b.time_us()) > 0) {
      b.advance_us(20);
      hm::hal::SonarEdge e;
      while (hm::hal::sonar_take_edge(&e)) {
        ASSERT_EQ(e.sensor, 3);
        drv_.on_edge(e, params_);
      }
      drv_.poll(b.time_us(), params_);
    }
  }
  hm::Hcsr04Params params_{};
  Hcsr04 drv_;
};

TEST_F(Hcsr04Driver, TriggerPulseThenExactRangeFromEdgeTimestamps) {
  SimBoard& b = SimBoard::instance();
  b.set_time_us(1000);
  ASSERT_EQ(drv_.fire(b.time_us()), hm::Status::Ok);
  EXPECT_EQ(drv_.fire(b.time_us()), hm::Status::Busy);
  EXPECT_TRUE(b.trigger_high(3));
  run_until(1100);
  ASSERT_EQ(b.triggers().size(), 1u);
  const hm::sim::TriggerPulse p = b.triggers()[0];
  EXPECT_TRUE(p.complete);
  EXPECT_GE(p.fall_us - p.rise_us, 10u);
  EXPECT_LE(p.fall_us - p.rise_us, 40u);  // one poll interval late at most
  // Echo rises 450 us after the burst and lasts 11648 us: 2000.0 mm at 20 C.
  b.inject_echo(3, p.fall_us + 450, 11648);
  run_until(p.fall_us + 20000);
  ASSERT_TRUE(drv_.done());
  hm::SonarReading r;
  ASSERT_TRUE(drv_.take(&r));
  EXPECT_EQ(r.status, hm::Status::Ok);
  EXPECT_EQ(r.echo_us, 11648u);
  EXPECT_EQ(r.range_mm, std::lround(reference_range_mm(11648, 20.0)));
  EXPECT_EQ(r.sensor, 3);
  EXPECT_EQ(r.fire_us, p.fall_us);
  EXPECT_EQ(drv_.phase(), Hcsr04::Phase::Idle);
  EXPECT_EQ(drv_.glitches(), 0);
}

TEST_F(Hcsr04Driver, NoEchoTimesOut) {
  SimBoard& b = SimBoard::instance();
  drv_.fire(b.time_us());
  run_until(29000);
  EXPECT_FALSE(drv_.done());
  run_until(31000);
  hm::SonarReading r;
  ASSERT_TRUE(drv_.take(&r));
  EXPECT_EQ(r.status, hm::Status::NoEcho);
  EXPECT_EQ(r.range_mm, 0);
}

TEST_F(Hcsr04Driver, EchoHeldHighPastTimeoutIsNoEchoAndItsFallIsNoGlitch) {
  SimBoard& b = SimBoard::instance();
  drv_.fire(b.time_us());
  run_until(100);
  const uint32_t fall = b.triggers()[0].fall_us;
  b.inject_echo(3, fall + 450, 38000);  // the sensor's "nothing there" pulse
  run_until(fall + 31000);
  EXPECT_EQ(drv_.phase(), Hcsr04::Phase::Holdoff);
  EXPECT_FALSE(drv_.done());
  run_until(fall + 39000);
  hm::SonarReading r;
  ASSERT_TRUE(drv_.take(&r));
  EXPECT_EQ(r.status, hm::Status::NoEcho);
  EXPECT_EQ(drv_.glitches(), 0);
}

TEST_F(Hcsr04Driver, MinimumAndMaximumRangeRejection) {
  SimBoard& b = SimBoard::instance();
  const uint32_t widths[] = {87, 117, 23292, 23350};  // 14.9 mm, 20.1 mm, 3999.6 mm, 4009.6 mm
  const hm::Status expected[] = {hm::Status::BelowMinRange, hm::Status::Ok, hm::Status::Ok,
                                 hm::Status::AboveMaxRange};
  for (int i = 0; i < 4; ++i) {
    drv_.fire(b.time_us());
    run_until(b.time_us() + 40);
    const uint32_t fall = b.triggers().back().fall_us;
    b.inject_echo(3, fall + 400, widths[i]);
    run_until(fall + 30000);
    hm::SonarReading r;
    ASSERT_TRUE(drv_.take(&r)) << i;
    EXPECT_EQ(r.status, expected[i]) << i;
    EXPECT_EQ(r.range_mm, std::lround(reference_range_mm(widths[i], 20.0))) << i;
  }
}

TEST_F(Hcsr04Driver, GlitchesAreCountedAndIgnored) {
  SimBoard& b = SimBoard::instance();
  // Edge without a trigger.
  b.inject_echo(3, 50, 300);
  run_until(1000);
  EXPECT_EQ(drv_.glitches(), 2);
  EXPECT_EQ(drv_.phase(), Hcsr04::Phase::Idle);
  // Fire; a falling edge before any rise, then a double rising edge, then the real fall.
  drv_.fire(b.time_us());
  run_until(b.time_us() + 40);
  const uint32_t fall = b.triggers().back().fall_us;
  b.inject_edge(3, fall + 100, 0);  // fall without rise: glitch
  b.inject_edge(3, fall + 300, 1);  // bounce rise ...
  b.inject_edge(3, fall + 500, 1);  // ... second rise restarts the echo: glitch
  b.inject_edge(3, fall + 500 + 5824, 0);
  run_until(fall + 10000);
  hm::SonarReading r;
  ASSERT_TRUE(drv_.take(&r));
  EXPECT_EQ(r.status, hm::Status::Ok);
  EXPECT_EQ(r.echo_us, 5824u);
  EXPECT_EQ(r.range_mm, 1000);
  EXPECT_EQ(drv_.glitches(), 4);
  // An edge while the trigger is still high (before the burst) is a glitch too.
  drv_.fire(b.time_us());
  b.inject_edge(3, b.time_us(), 1);
  run_until(b.time_us() + 5);
  EXPECT_EQ(drv_.glitches(), 5);
}

TEST_F(Hcsr04Driver, TemperatureChangesTheRange) {
  SimBoard& b = SimBoard::instance();
  params_.speed = hm::sound_speed_from_temp(-100);
  drv_.fire(b.time_us());
  run_until(40);
  b.inject_echo(3, b.triggers()[0].fall_us + 400, 10000);
  run_until(20000);
  hm::SonarReading r;
  ASSERT_TRUE(drv_.take(&r));
  EXPECT_EQ(r.range_mm, std::lround(reference_range_mm(10000, -10.0)));
  EXPECT_EQ(r.range_mm, 1626);
}

TEST_F(Hcsr04Driver, WorksAcrossTheMicrosecondWrap) {
  SimBoard& b = SimBoard::instance();
  b.set_time_us(0xFFFFF000u);
  drv_.fire(b.time_us());
  run_until(0xFFFFF040u);
  const uint32_t fall = b.triggers()[0].fall_us;
  b.inject_echo(3, fall + 450, 5824);  // wraps through 0 during the echo
  run_until(fall + 10000);
  hm::SonarReading r;
  ASSERT_TRUE(drv_.take(&r));
  EXPECT_EQ(r.status, hm::Status::Ok);
  EXPECT_EQ(r.range_mm, 1000);
}

}  // namespace
