// The simulated HAL (host_sim/hal): what the runner and tests rely on.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "hm/hal/hal.hpp"
#include "hm/sim/sim_board.hpp"

namespace {

using hm::sim::SimBoard;

TEST(SimHal, EdgesAppearOnlyWhenDueAndInTimeOrder) {
  SimBoard& b = SimBoard::instance();
  b.reset();
  b.inject_edge(2, 500, 1);
  b.inject_edge(1, 300, 1);
  b.inject_edge(2, 300, 0);  // same time as the previous: injection order
  hm::hal::SonarEdge e;
  b.set_time_us(299);
  EXPECT_FALSE(hm::hal::sonar_take_edge(&e));
  b.set_time_us(300);
  ASSERT_TRUE(hm::hal::sonar_take_edge(&e));
  EXPECT_EQ(e.sensor, 1);
  ASSERT_TRUE(hm::hal::sonar_take_edge(&e));
  EXPECT_EQ(e.sensor, 2);
  EXPECT_EQ(e.level, 0);
  EXPECT_FALSE(hm::hal::sonar_take_edge(&e));
  b.advance_us(1000);
  ASSERT_TRUE(hm::hal::sonar_take_edge(&e));
  EXPECT_EQ(e.t_us, 500u);
  EXPECT_EQ(b.pending_edges(), 0u);
}

TEST(SimHal, TriggerLogLimitKeepsRecentPulsesAndOpenOnes) {
  SimBoard& b = SimBoard::instance();
  b.reset();
  b.set_trigger_log_limit(4);
  uint32_t falls = 0;
  b.on_trigger_fall = [&](uint8_t, uint32_t) { ++falls; };
  hm::hal::sonar_trigger(1, true);  // stays open across the trimming below
  for (uint32_t i = 0; i < 100; ++i) {
    b.advance_us(100);
    hm::hal::sonar_trigger(0, true);
    b.advance_us(10);
    hm::hal::sonar_trigger(0, false);
  }
  // The open pulse pins the log's start, so the log keeps growing while it stays open ...
  EXPECT_EQ(b.triggers().size(), 101u);
  hm::hal::sonar_trigger(1, false);  // ... and its fall still reaches the world
  EXPECT_EQ(falls, 101u);
  for (uint32_t i = 0; i < 100; ++i) {
    b.advance_us(100);
    hm::hal::sonar_trigger(0, true);
    b.advance_us(10);
    hm::hal::sonar_trigger(0, false);
  }
  EXPECT_LE(b.triggers().size(), 8u);  // with none open it is trimmed to the limit
  EXPECT_EQ(b.triggers().back().sensor, 0u);
  EXPECT_TRUE(b.triggers().back().complete);
  b.set_trigger_log_limit(0);
  b.reset();
}

TEST(SimHal, TriggerPulsesAreRecordedAndReportedToTheWorld) {
  SimBoard& b = SimBoard::instance();
  b.reset();
  std::vector<uint32_t> falls;
  b.on_trigger_fall = [&](uint8_t, uint32_t t) { falls.push_back(t); };
  b.set_time_us(100);
  hm::hal::sonar_trigger(4, true);
  b.advance_us(12);
  hm::hal::sonar_trigger(4, false);
  hm::hal::sonar_trigger(4, false);  // already low: nothing
  ASSERT_EQ(b.triggers().size(), 1u);
  EXPECT_EQ(b.triggers()[0].rise_us, 100u);
  EXPECT_EQ(b.triggers()[0].fall_us, 112u);
  EXPECT_EQ(falls, std::vector<uint32_t>{112u});
}

TEST(SimHal, UartBackPressureAndRx) {
  SimBoard& b = SimBoard::instance();
  b.reset();
  b.uart_tx_capacity = 10;
  const uint8_t data[16] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
  EXPECT_EQ(hm::hal::uart_write(data, 16), 10);
  EXPECT_EQ(hm::hal::uart_tx_free(), 0);
  EXPECT_EQ(b.take_tx().size(), 10u);
  EXPECT_EQ(hm::hal::uart_tx_free(), 10);
  b.push_rx(data, 5);
  uint8_t out[3];
  EXPECT_EQ(hm::hal::uart_read(out, 3), 3);
  EXPECT_EQ(out[2], 3);
  EXPECT_EQ(hm::hal::uart_read(out, 3), 2);
  EXPECT_EQ(hm::hal::uart_read(out, 3), 0);
}

TEST(SimHal, CriticalSectionNestingIsChecked) {
  SimBoard& b = SimBoard::instance();
  b.reset();
  {
    hm::hal::CriticalSection outer;
    const uint8_t s = hm::hal::critical_enter();
    EXPECT_EQ(b.critical_depth, 2);
    hm::hal::critical_exit(s);
  }
  EXPECT_EQ(b.critical_depth, 0);
  EXPECT_EQ(b.critical_max_depth, 2);
  EXPECT_EQ(b.critical_mismatches, 0u);
  const uint8_t a = hm::hal::critical_enter();
  const uint8_t c = hm::hal::critical_enter();
  hm::hal::critical_exit(a);  // exits swapped: a bug the board notices
  hm::hal::critical_exit(c);
  EXPECT_GT(b.critical_mismatches, 0u);
}

TEST(SimHal, MotorsServoAdcWatchdogTime) {
  SimBoard& b = SimBoard::instance();
  b.reset();
  hm::hal::motor_set(300, -400);
  EXPECT_EQ(b.motor_left_duty, 255);
  EXPECT_EQ(b.motor_right_duty, -255);
  hm::hal::servo_set(-20000);
  EXPECT_EQ(b.servo_angle_bam, -16384);
  b.set_adc(hm::hal::AdcChannel::Ground, 2000);
  EXPECT_EQ(hm::hal::adc_get(hm::hal::AdcChannel::Ground), 1023);
  hm::hal::watchdog_enable(100);
  b.advance_us(90000);
  hm::hal::watchdog_feed();
  b.advance_us(90000);
  EXPECT_FALSE(b.watchdog_expired());
  b.advance_us(20000);
  EXPECT_TRUE(b.watchdog_expired());
  EXPECT_EQ(hm::hal::time_ms(), 200u);
  b.set_time_us(0xFFFFFFF0u);
  b.advance_us(0x20);  // wraps: time_ms keeps counting
  EXPECT_EQ(hm::hal::time_us(), 0x10u);
  EXPECT_EQ(hm::hal::time_ms(), (200000ull + 0xFFFFFFF0ull - 200000ull + 0x20ull) / 1000ull);
  b.add_encoder_counts(-3, 70000);
  hm::hal::EncoderCounts c;
  hm::hal::encoder_read(&c);
  EXPECT_EQ(c.left, 65533);
  EXPECT_EQ(c.right, 70000 - 65536);
}

}  // namespace
