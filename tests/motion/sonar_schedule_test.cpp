// Sonar firing schedule (hm/core/sonar_schedule.hpp) on the simulated HAL: a world callback
// answers each trigger with an echo, and the recorded trigger pulses are checked for crosstalk.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <vector>

#include "hm/core/sonar_schedule.hpp"
#include "hm/sim/sim_board.hpp"

namespace {

using hm::sim::SimBoard;

int ring_distance(int a, int b, int n) {
  const int d = std::abs(a - b) % n;
  return std::min(d, n - d);
}

// Range the "world" returns for sensor i: distinct per sensor so readings can be told apart.
uint32_t echo_width_us(uint8_t sensor) {
  return 1000u + 500u * sensor;
}

struct ScheduleRun {
  std::vector<hm::BearingReading> readings;
  std::vector<std::pair<uint32_t, uint32_t>> active;  // per trigger: [fall, echo end]
};

// Runs the scheduler for duration_us polling every 100 us, answering triggers with echoes.
ScheduleRun run_schedule(hm::SonarScheduler& s, uint32_t duration_us) {
  SimBoard& b = SimBoard::instance();
  ScheduleRun run;
  b.on_trigger_fall = [&](uint8_t sensor, uint32_t fall_us) {
    b.inject_echo(sensor, fall_us + 400, echo_width_us(sensor));
  };
  const uint32_t end = b.time_us() + duration_us;
  while (static_cast<int32_t>(end - b.time_us()) > 0) {
    b.advance_us(100);
    s.poll(b.time_us());
    hm::BearingReading r;
    while (s.take(&r)) run.readings.push_back(r);
  }
  return run;
}

TEST(SonarSchedule, RingOfEightFiresOppositePairsAndNeverNeighboursTogether) {
  SimBoard::instance().reset();
  hm::SonarScheduler s;
  ASSERT_EQ(
      s.init(hm::kRingScheduleDefaults, hm::kHcsr04Defaults, hm::sound_speed_from_temp(200), 0),
      hm::Status::Ok);
  EXPECT_EQ(s.per_slot(), 2);
  EXPECT_EQ(s.slots(), 4);
  const ScheduleRun run = run_schedule(s, 2000000);
  const auto& trig = SimBoard::instance().triggers();
  ASSERT_GT(trig.size(), 100u);
  // Any two sensors whose measurement windows (trigger fall .. fall + timeout) overlap must be
  // at least the gap apart on the ring.
  const uint32_t window = hm::kHcsr04Defaults.timeout_us;
  for (size_t i = 0; i < trig.size(); ++i) {
    for (size_t j = i + 1; j < trig.size() && trig[j].rise_us - trig[i].fall_us < window; ++j) {
      const uint32_t end_i = trig[i].fall_us + 400 + echo_width_us(trig[i].sensor);
      if (trig[j].rise_us > end_i) continue;  // i finished before j fired
      EXPECT_GE(ring_distance(trig[i].sensor, trig[j].sensor, 8), 2)
          << "sensors " << int(trig[i].sensor) << " and " << int(trig[j].sensor);
    }
  }
  // Every sensor fires, equally often, and every reading has its sensor's bearing and range.
  std::vector<int> fired(8, 0);
  for (const auto& t : trig) ++fired[t.sensor];
  for (size_t i = 0; i < 8; ++i) EXPECT_NEAR(fired[i], fired[0], 1) << i;
  for (const auto& r : run.readings) {
    EXPECT_EQ(r.reading.status, hm::Status::Ok);
    EXPECT_EQ(r.reading.echo_us, echo_width_us(r.reading.sensor));
    EXPECT_EQ(static_cast<uint16_t>(r.bearing_bam), static_cast<uint16_t>(r.reading.sensor * 8192));
  }
  EXPECT_GE(run.readings.size(), trig.size() - 2);
  EXPECT_GT(s.cycles(), 10);
  EXPECT_EQ(s.glitches(), 0);
}

TEST(SonarSchedule, GapTableNeverFiresTwoSensorsCloserThanTheGap) {
  struct Case {
    uint8_t count, gap, together;
    uint8_t expect_per_slot;
  };
  const Case cases[] = {{8, 2, 2, 2}, {8, 2, 4, 4}, {8, 3, 4, 2}, {8, 5, 2, 1},
                        {6, 3, 3, 2}, {5, 2, 2, 1}, {4, 2, 2, 2}, {1, 1, 2, 1}};
  for (const Case& c : cases) {
    if (c.count > HM_CFG_SONAR_COUNT) continue;
    SimBoard::instance().reset();
    hm::SonarScheduleConfig cfg = hm::kRingScheduleDefaults;
    cfg.count = c.count;
    cfg.gap = c.gap;
    cfg.max_together = c.together;
    hm::SonarScheduler s;
    ASSERT_EQ(s.init(cfg, hm::kHcsr04Defaults, hm::sound_speed_from_temp(200), 0), hm::Status::Ok);
    EXPECT_EQ(s.per_slot(), c.expect_per_slot) << int(c.count) << "/" << int(c.gap);
    std::set<int> covered;
    for (uint8_t slot = 0; slot < s.slots(); ++slot) {
      for (uint8_t a = 0; a < s.per_slot(); ++a) {
        covered.insert(s.slot_sensor(slot, a));
        for (uint8_t b2 = static_cast<uint8_t>(a + 1); b2 < s.per_slot(); ++b2) {
          EXPECT_GE(ring_distance(s.slot_sensor(slot, a), s.slot_sensor(slot, b2), c.count), c.gap);
        }
      }
    }
    EXPECT_EQ(covered.size(), c.count);
  }
}

TEST(SonarSchedule, InvalidConfigIsRejected) {
  hm::SonarScheduler s;
  hm::SonarScheduleConfig cfg = hm::kRingScheduleDefaults;
  cfg.count = HM_CFG_SONAR_COUNT + 1;
  EXPECT_EQ(s.init(cfg, hm::kHcsr04Defaults, hm::sound_speed_from_temp(200), 0),
            hm::Status::Invalid);
  cfg = hm::kRingScheduleDefaults;
  cfg.gap = 0;
  EXPECT_EQ(s.init(cfg, hm::kHcsr04Defaults, hm::sound_speed_from_temp(200), 0),
            hm::Status::Invalid);
}

TEST(SonarSchedule, ServoSweepStepsBackAndForthAndWaitsForTheServo) {
  SimBoard& b = SimBoard::instance();
  b.reset();
  hm::SonarScheduler s;
  ASSERT_EQ(
      s.init(hm::kSweepScheduleDefaults, hm::kHcsr04Defaults, hm::sound_speed_from_temp(200), 0),
      hm::Status::Ok);
  EXPECT_EQ(b.servo_angle_bam, -16384);
  // Record the servo angle at each trigger.
  std::vector<int16_t> angle_at_fire;
  std::vector<uint32_t> servo_change_us;
  int16_t last_angle = b.servo_angle_bam;
  b.on_trigger_fall = [&](uint8_t sensor, uint32_t fall_us) {
    angle_at_fire.push_back(b.servo_angle_bam);
    b.inject_echo(sensor, fall_us + 400, 2000);
  };
  std::vector<hm::BearingReading> readings;
  for (int i = 0; i < 60000; ++i) {  // 6 s
    b.advance_us(100);
    s.poll(b.time_us());
    if (b.servo_angle_bam != last_angle) {
      servo_change_us.push_back(b.time_us());
      last_angle = b.servo_angle_bam;
    }
    hm::BearingReading r;
    while (s.take(&r)) readings.push_back(r);
  }
  ASSERT_GT(readings.size(), 30u);
  // 13 positions -90..+90 in 15 deg steps (2731 bam; the last step is clamped to +90).
  std::vector<int16_t> expected;
  int dir = 1;
  int a = -16384;
  for (size_t i = 0; i < readings.size(); ++i) {
    expected.push_back(static_cast<int16_t>(a));
    int next = a + dir * 2731;
    if (next > 16384 || next < -16384) {
      dir = -dir;
      next = std::clamp(a + dir * 2731, -16384, 16384);
    }
    a = next;
  }
  for (size_t i = 0; i < readings.size(); ++i) {
    EXPECT_EQ(readings[i].bearing_bam, expected[i]) << i;
    EXPECT_EQ(angle_at_fire[i], expected[i]) << i;
    EXPECT_EQ(readings[i].reading.sensor, 0);
  }
  // Each trigger comes at least servo_settle_us after the servo moved.
  const auto& trig = b.triggers();
  for (uint32_t change : servo_change_us) {
    for (const auto& t : trig) {
      if (t.rise_us >= change) {
        EXPECT_GE(t.rise_us - change, hm::kSweepScheduleDefaults.servo_settle_us);
        break;
      }
    }
  }
  EXPECT_GE(s.cycles(), 2);
}

TEST(SonarSchedule, StrayEdgesForUnusedSensorsAreCountedAsGlitches) {
  SimBoard& b = SimBoard::instance();
  b.reset();
  hm::SonarScheduleConfig cfg = hm::kRingScheduleDefaults;
  cfg.count = 1;
  hm::SonarScheduler s;
  ASSERT_EQ(s.init(cfg, hm::kHcsr04Defaults, hm::sound_speed_from_temp(200), 0), hm::Status::Ok);
  b.inject_edge(HM_CFG_SONAR_COUNT - 1 > 0 ? HM_CFG_SONAR_COUNT - 1 : 0, 10, 1);
  b.advance_us(20);
  s.poll(b.time_us());
  EXPECT_EQ(s.glitches(), 1);
}

}  // namespace
