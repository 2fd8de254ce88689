// The firmware app on the simulated HAL: boot Hello, obeying Mode/Goal/Velocity, link-silence
// stop, garbage tolerance, telemetry rate, sonar -> grid deltas, window scroll -> strips + acks.
// The bridge side is played with hm_proto's own encoder/decoder.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "app_rig.hpp"
#include "hm/app/app.hpp"
#include "hm/app/delta_tracker.hpp"
#include "hm/app/strip_queue.hpp"
#include "hm/core/grid.hpp"
#include "hm/core/self_test.hpp"
#include "hm/proto/frame.hpp"
#include "hm/sim/sim_board.hpp"

namespace {

using hm::sim::SimBoard;
namespace proto = hm::proto;

using hm_test::AppRig;
using hm_test::RxFrame;

proto::Mode mode_msg(proto::RobotMode m) {
  proto::Mode msg{};
  msg.mode = static_cast<uint8_t>(m);
  return msg;
}

TEST(App, BootSendsHelloFirst) {
  AppRig r;
  r.collect();
  ASSERT_FALSE(r.frames_.empty());
  EXPECT_EQ(r.bad_frames_, 0);
  ASSERT_EQ(r.frames_[0].type, proto::MsgType::Hello);
  const auto h = r.decode<proto::Hello>(r.frames_[0]);
  EXPECT_EQ(h.protocol_version, proto::kProtocolVersion);
  EXPECT_EQ(h.schema_hash, proto::kSchemaHash);
  EXPECT_EQ(std::string(h.board_name, strnlen(h.board_name, sizeof(h.board_name))),
            HM_CFG_BOARD_NAME);
  EXPECT_EQ(h.grid_w_cells, hm::kGridW);
  EXPECT_EQ(h.grid_h_cells, hm::kGridH);
  EXPECT_EQ(h.cell_mm, hm::kGridCellMm);
  EXPECT_EQ(h.reset_cause_flags, 0x01);
  EXPECT_TRUE(AppRig::board().watchdog_enabled);
  // A Boot StatusLog follows.
  const auto logs = r.take(proto::MsgType::StatusLog);
  ASSERT_FALSE(logs.empty());
  EXPECT_EQ(r.decode<proto::StatusLog>(logs[0]).event_id,
            static_cast<uint16_t>(proto::EventId::Boot));
}

TEST(App, IdleAtBootMotorsOffWatchdogFed) {
  AppRig r;
  r.run_ms(2000);
  EXPECT_EQ(AppRig::board().motor_left_duty, 0);
  EXPECT_EQ(AppRig::board().motor_right_duty, 0);
  EXPECT_FALSE(AppRig::board().watchdog_expired());
  EXPECT_GT(AppRig::board().watchdog_feeds, 1000u);
  EXPECT_FALSE(hm::app::app_status().link_up);
}

TEST(App, TelemetryAtConfiguredRate) {
  AppRig r;
  r.run_ms(1000);
  const auto t = r.take(proto::MsgType::Telemetry);
  // 1000 ms / HM_CFG_APP_TELEMETRY_MS, first at 7 ms.
  EXPECT_NEAR(static_cast<double>(t.size()), 1000.0 / HM_CFG_APP_TELEMETRY_MS, 1.0);
  EXPECT_EQ(r.take(proto::MsgType::StatusLog).size(), 2u);  // Boot + one periodic
}

TEST(App, GoalModeDrivesTowardGoalAndAcks) {
  AppRig r;
  r.send(mode_msg(proto::RobotMode::Goal));
  proto::Goal g{};
  g.x_mm = 2000;
  g.y_mm = 0;
  r.send(g);
  r.run_ms(100);
  const auto acks = r.take(proto::MsgType::Ack);
  ASSERT_EQ(acks.size(), 2u);
  for (const auto& a : acks) EXPECT_EQ(r.decode<proto::Ack>(a).result, 0u);
  EXPECT_EQ(r.decode<proto::Ack>(acks[0]).acked_type, static_cast<uint8_t>(proto::MsgType::Mode));
  EXPECT_TRUE(hm::app::app_status().link_up);
  EXPECT_EQ(hm::app::app_status().mode, hm::DriveMode::Goal);
  EXPECT_EQ(hm::app::app_status().winner, hm::BehaviourId::Goal);
  // Goal straight ahead: both wheels forward at cruise duty.
  EXPECT_GT(AppRig::board().motor_left_duty, 0);
  EXPECT_EQ(AppRig::board().motor_left_duty, AppRig::board().motor_right_duty);
  EXPECT_EQ(AppRig::board().motor_left_duty, hm::kDefaultBehaviourConfig.cruise_duty);

  // A goal to the left: the robot pivots left (right wheel forward, left backward).
  proto::Goal left{};
  left.x_mm = 0;
  left.y_mm = 2000;
  r.send(left);
  r.run_ms(50);
  EXPECT_LT(AppRig::board().motor_left_duty, 0);
  EXPECT_GT(AppRig::board().motor_right_duty, 0);
}

TEST(App, ManualVelocityAndItsTimeout) {
  AppRig r;
  r.send(mode_msg(proto::RobotMode::Manual));
  proto::Velocity v{};
  v.v_mm_s = 200;
  v.omega_mrad_s = 0;
  v.timeout_ms = 300;
  r.send(v);
  r.run_ms(50);
  const int16_t expect =
      static_cast<int16_t>(std::lround(200.0 * 255 / hm::kDefaultBehaviourConfig.full_speed_mm_s));
  EXPECT_EQ(AppRig::board().motor_left_duty, expect);
  EXPECT_EQ(AppRig::board().motor_right_duty, expect);
  // Keep the link alive with pings but send no new velocity: the command lapses after 300 ms.
  for (int i = 0; i < 4; ++i) {
    proto::Ping p{};
    p.token = static_cast<uint32_t>(i);
    r.send(p);
    r.run_ms(100);
  }
  EXPECT_TRUE(hm::app::app_status().link_up);
  EXPECT_EQ(AppRig::board().motor_left_duty, 0);
  EXPECT_EQ(r.take(proto::MsgType::Pong).size(), 4u);
}

TEST(App, LinkSilenceStopsMotors) {
  AppRig r;
  r.send(mode_msg(proto::RobotMode::Explore));
  r.run_ms(100);
  EXPECT_GT(AppRig::board().motor_left_duty, 0);  // wandering
  r.run_ms(HM_CFG_APP_LINK_TIMEOUT_MS - 150);
  EXPECT_GT(AppRig::board().motor_left_duty, 0);  // still within the timeout
  r.run_ms(200);
  EXPECT_FALSE(hm::app::app_status().link_up);
  EXPECT_EQ(AppRig::board().motor_left_duty, 0);
  EXPECT_EQ(AppRig::board().motor_right_duty, 0);
  EXPECT_EQ(hm::app::app_status().mode, hm::DriveMode::Stop);
  // Link back: nothing moves until a mode is commanded again.
  proto::Ping p{};
  r.send(p);
  r.run_ms(100);
  EXPECT_TRUE(hm::app::app_status().link_up);
  EXPECT_EQ(AppRig::board().motor_left_duty, 0);
}

TEST(App, GarbageIsCountedAndIgnored) {
  AppRig r;
  std::mt19937 rng(11);
  std::vector<uint8_t> junk(3000);
  for (auto& b : junk) b = static_cast<uint8_t>(rng());
  r.send_raw(junk);
  r.run_ms(200);
  const uint16_t rejected = hm::app::app_status().rx_rejected;
  EXPECT_GT(rejected, 5u);
  EXPECT_EQ(AppRig::board().motor_left_duty, 0);
  // A valid but undecodable message (Mode with a bad value) is rejected and Acked with the error.
  proto::Mode bad{};
  bad.mode = 99;
  r.send(bad);
  r.run_ms(20);
  EXPECT_EQ(hm::app::app_status().rx_rejected, rejected + 1);
  // After the garbage, valid commands still work.
  r.clear_frames();
  r.send(mode_msg(proto::RobotMode::Explore));
  r.run_ms(60);
  EXPECT_GT(AppRig::board().motor_left_duty, 0);
  EXPECT_EQ(r.take(proto::MsgType::Ack).size(), 1u);
  EXPECT_EQ(r.bad_frames_, 0);
}

TEST(App, WaypointsAdvanceAndReportGoalReached) {
  AppRig r;
  r.send(mode_msg(proto::RobotMode::Goal));
  proto::Waypoints w{};
  w.count = 2;
  w.points[0] = {40, 0};  // within reach of the start: reached at once
  w.points[1] = {0, -3000};
  r.send(w);
  r.run_ms(200);
  EXPECT_EQ(hm::app::app_status().waypoint_count, 2u);
  EXPECT_EQ(hm::app::app_status().waypoint_index, 1u);
  bool reported = false;
  for (const auto& f : r.take(proto::MsgType::StatusLog)) {
    const auto s = r.decode<proto::StatusLog>(f);
    if (s.event_id == static_cast<uint16_t>(proto::EventId::GoalReached) && s.value == 0)
      reported = true;
  }
  EXPECT_TRUE(reported);
  // The second point is to the right (-90 deg): pivot clockwise.
  EXPECT_GT(AppRig::board().motor_left_duty, 0);
  EXPECT_LT(AppRig::board().motor_right_duty, 0);
  // Appending past the capacity is refused with Full.
  proto::Waypoints more{};
  more.flags = proto::kWaypointsAppend;
  more.count = static_cast<uint8_t>(HM_CFG_APP_WAYPOINTS);
  r.send(more);
  r.run_ms(20);
  const auto acks = r.take(proto::MsgType::Ack);
  ASSERT_FALSE(acks.empty());
  EXPECT_EQ(r.decode<proto::Ack>(acks.back()).result, static_cast<uint8_t>(hm::Status::Full));
}

TEST(App, SquareModeDrivesTheLabSquareAndReturns) {
  AppRig r;
  r.send(mode_msg(proto::RobotMode::Square));
  // Ideal wheels: encoder counts follow the duty (full duty = 400 mm/s), no slip. Truth is
  // integrated independently in double from the same wheel motion.
  const double mm_per_count =
      M_PI * HM_CFG_APP_WHEEL_DIAMETER_UM / 1000.0 /
      (HM_CFG_APP_COUNTS_PER_MOTOR_REV * HM_CFG_APP_GEAR_NUM / HM_CFG_APP_GEAR_DEN);
  const double base_mm = HM_CFG_APP_WHEEL_BASE_UM / 1000.0;
  double acc_l = 0, acc_r = 0, x = 0, y = 0, th = 0;
  int ms = 0;
  for (; ms < 60000; ++ms) {
    if (ms % 300 == 0) r.send(proto::Ping{});
    acc_l += AppRig::board().motor_left_duty / 255.0 * 0.4 / mm_per_count;
    acc_r += AppRig::board().motor_right_duty / 255.0 * 0.4 / mm_per_count;
    const int32_t dl = static_cast<int32_t>(acc_l), dr = static_cast<int32_t>(acc_r);
    acc_l -= dl;
    acc_r -= dr;
    AppRig::board().add_encoder_counts(dl, dr);
    const double d = (dl + dr) / 2.0 * mm_per_count, dth = (dr - dl) * mm_per_count / base_mm;
    x += d * std::cos(th + dth / 2);
    y += d * std::sin(th + dth / 2);
    th += dth;
    r.run_ms(1);
    if (ms > 100 &&
        hm::app::app_status().robot_mode == static_cast<uint8_t>(proto::RobotMode::Idle))
      break;
  }
  EXPECT_LT(ms, 60000) << "square did not finish";
  r.run_ms(100);  // the completion event goes out with the next map/status tick
  std::printf("square: %d ms, closure error x %.1f mm y %.1f mm heading %.2f deg\n", ms, x, y,
              std::remainder(th, 2 * M_PI) * 180 / M_PI);
  // Back at the start, facing the start heading (one full CCW turn).
  EXPECT_NEAR(x, 0, 30);
  EXPECT_NEAR(y, 0, 30);
  EXPECT_NEAR(std::remainder(th, 2 * M_PI), 0, 3 * M_PI / 180);
  // The firmware's own estimate agrees with the truth (ideal wheels) to within three encoder
  // counts: truth integrates every 1 ms, the firmware once per control tick, so with coarse counts
  // (2.75 mm on the thesis robot) the midpoint headings differ by up to a count's worth per turn.
  const double tol_mm = std::max(3.0, 3.0 * mm_per_count);
  EXPECT_NEAR(hm::app::app_status().x_mm, x, tol_mm);
  EXPECT_NEAR(hm::app::app_status().y_mm, y, tol_mm);
  bool done = false;
  for (const auto& f : r.take(proto::MsgType::StatusLog)) {
    const auto st = r.decode<proto::StatusLog>(f);
    if (st.event_id == static_cast<uint16_t>(proto::EventId::GoalReached) && st.value == -1)
      done = true;
  }
  EXPECT_TRUE(done);
  EXPECT_EQ(AppRig::board().motor_left_duty, 0);
  // Telemetry during the square names it.
  bool named = false;
  for (const auto& f : r.take(proto::MsgType::Telemetry)) {
    if (r.decode<proto::Telemetry>(f).behaviour_id ==
        static_cast<uint8_t>(proto::BehaviourId::Square))
      named = true;
  }
  EXPECT_TRUE(named);
}

TEST(App, GoalWithHeadingEndsWithAFinalTurn) {
  AppRig r;
  r.send(mode_msg(proto::RobotMode::Goal));
  proto::Goal g{};
  g.x_mm = 40;  // within reach: only the final turn remains
  g.y_mm = 0;
  g.heading_bam = 16384;  // face +y
  g.flags = proto::kGoalHasHeading;
  r.send(g);
  const double mm_per_count =
      M_PI * HM_CFG_APP_WHEEL_DIAMETER_UM / 1000.0 /
      (HM_CFG_APP_COUNTS_PER_MOTOR_REV * HM_CFG_APP_GEAR_NUM / HM_CFG_APP_GEAR_DEN);
  double acc_l = 0, acc_r = 0;
  bool turned_left = false;
  for (int ms = 0; ms < 5000; ++ms) {
    if (ms % 300 == 0) r.send(proto::Ping{});
    turned_left = turned_left ||
                  (AppRig::board().motor_left_duty < 0 && AppRig::board().motor_right_duty > 0);
    acc_l += AppRig::board().motor_left_duty / 255.0 * 0.4 / mm_per_count;
    acc_r += AppRig::board().motor_right_duty / 255.0 * 0.4 / mm_per_count;
    const int32_t dl = static_cast<int32_t>(acc_l), dr = static_cast<int32_t>(acc_r);
    acc_l -= dl;
    acc_r -= dr;
    AppRig::board().add_encoder_counts(dl, dr);
    r.run_ms(1);
  }
  EXPECT_TRUE(turned_left);
  EXPECT_NEAR(hm::app::app_status().heading_bam, 16384, 16384 / 30);  // within 3 degrees
  EXPECT_EQ(AppRig::board().motor_left_duty, 0);
  EXPECT_EQ(AppRig::board().motor_right_duty, 0);
}

TEST(App, SlowTickCountsAnOverrunAndReportsIt) {
  AppRig r;
  r.run_ms(50);
  EXPECT_EQ(hm::app::app_status().loop_overruns, 0u);
  // The next sonar trigger "takes" 15 ms inside app_step (time advances during the tick).
  bool once = true;
  SimBoard::instance().on_trigger_fall = [&once](uint8_t, uint32_t) {
    if (once) SimBoard::instance().advance_us(15000);
    once = false;
  };
  r.run_ms(200);
  SimBoard::instance().on_trigger_fall = nullptr;
  EXPECT_GE(hm::app::app_status().loop_overruns, 1u);
  bool reported = false;
  for (const auto& f : r.take(proto::MsgType::StatusLog)) {
    const auto st = r.decode<proto::StatusLog>(f);
    if (st.event_id == static_cast<uint16_t>(proto::EventId::LoopOverrun)) {
      reported = true;
      EXPECT_GE(st.value, 15000);
      EXPECT_GE(st.loop_overruns, 1u);
    }
  }
  EXPECT_TRUE(reported);
}

TEST(App, UnknownModeIsRefused) {
  AppRig r;
  proto::Mode m{};
  m.mode = 7;  // not a RobotMode: the codec rejects it
  r.send(m);
  r.run_ms(30);
  const auto acks = r.take(proto::MsgType::Ack);
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_NE(r.decode<proto::Ack>(acks[0]).result, 0u);
}

// Sonar echoes from the simulated board: every sensor sees a wall at 1000 mm.
void echo_wall(uint16_t range_mm) {
  SimBoard::instance().on_trigger_fall = [range_mm](uint8_t sensor, uint32_t fall_us) {
    const uint32_t width_us = static_cast<uint32_t>(std::lround(range_mm * 2 / 0.34342));
    SimBoard::instance().inject_echo(sensor, fall_us + 450, width_us);
  };
}

// The self-test (Mode SelfTest) on a board with faults: sonar 3 never echoes, the right encoder
// counts backwards. The report must show exactly that, the motors must have driven one wheel at a
// time, and the robot must be Idle with its motors off afterwards.
TEST(App, SelfTestReportsSonarsWheelsAndAnalogInputs) {
  AppRig r;
  SimBoard& b = AppRig::board();
  b.on_trigger_fall = [](uint8_t sensor, uint32_t fall_us) {
    if (sensor == 3) return;  // unplugged: no echo pulse at all, the driver times out
    const uint16_t range_mm = static_cast<uint16_t>(800 + 100 * sensor);
    const uint32_t width_us = static_cast<uint32_t>(std::lround(range_mm * 2 / 0.34342));
    SimBoard::instance().inject_echo(sensor, fall_us + 450, width_us);
  };
  b.set_adc(hm::hal::AdcChannel::LightLeft, 512);
  b.set_adc(hm::hal::AdcChannel::LightRight, 0);
  b.set_adc(hm::hal::AdcChannel::Ground, 1023);
  r.send(mode_msg(proto::RobotMode::SelfTest));
  bool left_alone = false, right_alone = false, both = false;
  for (int t_ms = 0; t_ms < 15000 && r.take(proto::MsgType::SelfTestReport).empty(); t_ms += 10) {
    if (t_ms % 200 == 0) r.send(proto::Ping{});
    r.run_ms(10);
    // Wheels: 1 count per 40 duty per 10 ms; the right encoder is wired backwards.
    const int32_t dl = b.motor_left_duty / 40, dr = b.motor_right_duty / 40;
    b.add_encoder_counts(dl, -dr);
    left_alone |= b.motor_left_duty > 0 && b.motor_right_duty == 0;
    right_alone |= b.motor_right_duty > 0 && b.motor_left_duty == 0;
    both |= b.motor_left_duty != 0 && b.motor_right_duty != 0;
  }
  const auto reports = r.take(proto::MsgType::SelfTestReport);
  ASSERT_EQ(reports.size(), 1u);
  const auto rep = r.decode<proto::SelfTestReport>(reports[0]);
  const auto acks = r.acks_of(proto::MsgType::Mode);
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].result, static_cast<uint8_t>(hm::Status::Ok));
  EXPECT_TRUE(left_alone && right_alone);
  EXPECT_FALSE(both);
  EXPECT_EQ(rep.flags & proto::kSelfTestQuadrature, proto::kSelfTestQuadrature);
  ASSERT_EQ(rep.count, HM_CFG_SONAR_COUNT);
  for (uint8_t i = 0; i < rep.count; ++i) {
    const proto::SelfTestSonar& s = rep.sonars[i];
    EXPECT_GE(s.pings, hm::kSelfTestDefaults.pings) << "sonar " << int(i);
    if (i == 3) {
      EXPECT_EQ(s.echoes, 0u);
      EXPECT_EQ(s.min_mm, 0u);
      EXPECT_EQ(s.max_mm, 0u);
    } else {
      EXPECT_EQ(s.echoes, s.pings) << "sonar " << int(i);
      EXPECT_NEAR(s.min_mm, 800 + 100 * i, 3) << "sonar " << int(i);
      EXPECT_NEAR(s.max_mm, 800 + 100 * i, 3) << "sonar " << int(i);
    }
  }
  // 600 ms at duty 160: 4 counts per 10 ms, 240 in all (a tick either way).
  EXPECT_NEAR(rep.run_counts[0][0], 240, 12);
  EXPECT_EQ(rep.run_counts[0][1], 0);
  EXPECT_EQ(rep.run_counts[1][0], 0);
  EXPECT_NEAR(rep.run_counts[1][1], -240, 12);
  EXPECT_EQ(rep.adc_min_counts[0], 512u);
  EXPECT_EQ(rep.adc_max_counts[0], 512u);
  EXPECT_EQ(rep.adc_min_counts[1], 0u);
  EXPECT_EQ(rep.adc_max_counts[2], 1020u);  // steps of 4
  EXPECT_EQ(hm::app::app_status().robot_mode, static_cast<uint8_t>(proto::RobotMode::Idle));
  r.send(proto::Ping{});
  r.run_ms(100);
  EXPECT_EQ(b.motor_left_duty, 0);
  EXPECT_EQ(b.motor_right_duty, 0);
}

// A silent link ends the self-test at once: motors off, no report; the next Mode SelfTest starts
// a whole new test (the aborted one does not linger as running).
TEST(App, SelfTestStopsWhenTheLinkGoesSilent) {
  AppRig r;
  r.send(mode_msg(proto::RobotMode::SelfTest));
  r.run_ms(12000);  // no Ping: the link times out after 1 s, long before the wheels run
  EXPECT_TRUE(r.take(proto::MsgType::SelfTestReport).empty());
  EXPECT_EQ(hm::app::app_status().robot_mode, static_cast<uint8_t>(proto::RobotMode::Idle));
  EXPECT_EQ(AppRig::board().motor_left_duty, 0);
  EXPECT_EQ(AppRig::board().motor_right_duty, 0);
  r.send(mode_msg(proto::RobotMode::SelfTest));
  for (int t_ms = 0; t_ms < 15000 && r.take(proto::MsgType::SelfTestReport).empty(); t_ms += 200) {
    r.send(proto::Ping{});
    r.run_ms(200);
  }
  const auto reports = r.take(proto::MsgType::SelfTestReport);
  ASSERT_EQ(reports.size(), 1u);
  const auto rep = r.decode<proto::SelfTestReport>(reports[0]);
  // Every sonar timed out (no echo injected) and was pinged the full count of the new test, not
  // the pings of the 12 silent seconds (which an aborted test left running would have counted).
  for (uint8_t i = 0; i < rep.count; ++i) {
    EXPECT_GE(rep.sonars[i].pings, hm::kSelfTestDefaults.pings);
    EXPECT_LE(rep.sonars[i].pings, hm::kSelfTestDefaults.pings + 3);
  }
}

TEST(App, SonarReadingsMapTheGridAndSendDeltasAndScans) {
  AppRig r;
  echo_wall(1000);
  r.run_ms(1500);
  EXPECT_GT(hm::app::app_status().sonar_readings, 10u);
  EXPECT_EQ(hm::app::app_status().sonar_rejected, 0u);
  const auto scans = r.take(proto::MsgType::SonarScan);
  ASSERT_FALSE(scans.empty());
  const auto s = r.decode<proto::SonarScan>(scans[0]);
  ASSERT_GT(s.count, 0u);
  EXPECT_NEAR(s.readings[0].range_mm, 1000, 2);
  const auto deltas = r.take(proto::MsgType::GridDelta);
  ASSERT_FALSE(deltas.empty());
  // Some delta must report an occupied cell about 1000 mm (+ ring radius) from the robot.
  bool hit = false;
  for (const auto& f : deltas) {
    const auto d = r.decode<proto::GridDelta>(f);
    for (uint8_t i = 0; i < d.count; ++i) {
      if (d.cells[i].value == 0) continue;
      const int wx = d.origin_x_cells + d.cells[i].cell_index % hm::kGridW;
      const int wy = d.origin_y_cells + d.cells[i].cell_index / hm::kGridW;
      const double dist = std::hypot((wx + 0.5) * hm::kGridCellMm, (wy + 0.5) * hm::kGridCellMm);
      if (std::fabs(dist - 1000 - HM_CFG_APP_SONAR_RING_MM) < 2.0 * hm::kGridCellMm) hit = true;
    }
  }
  EXPECT_TRUE(hit);
  SimBoard::instance().on_trigger_fall = nullptr;
}

TEST(App, DrivingScrollsWindowStripsAreResentUntilAcked) {
  AppRig r;
  echo_wall(600);
  r.run_ms(500);  // map around the start
  // Drive +x at ~0.5 m/s for 6 s by injecting encoder counts. The window's trailing edge (half a
  // window behind the robot) reaches the mapped area after ~2 m. The bridge acks every strip but
  // the first one, which must then come again every resend period.
  const double mm_per_count =
      M_PI * HM_CFG_APP_WHEEL_DIAMETER_UM / 1000.0 /
      (HM_CFG_APP_COUNTS_PER_MOTOR_REV * HM_CFG_APP_GEAR_NUM / HM_CFG_APP_GEAR_DEN);
  double acc = 0;
  int first_seq = -1;
  int first_sends = 0;
  std::vector<int> sends(65536, 0);
  size_t handled = 0;
  auto serve = [&] {
    for (; handled < r.frames_.size(); ++handled) {
      if (r.frames_[handled].type != proto::MsgType::GridStrip) continue;
      const auto st = r.decode<proto::GridStrip>(r.frames_[handled]);
      EXPECT_EQ(st.axis,
                static_cast<uint8_t>(proto::StripAxis::Column));  // moving +x evicts columns
      ++sends[st.strip_seq];
      if (first_seq < 0) first_seq = st.strip_seq;
      if (st.strip_seq == first_seq) {
        ++first_sends;
        continue;
      }
      proto::StripAck a{};
      a.strip_seq = st.strip_seq;
      r.send(a);
    }
  };
  for (int i = 0; i < 6000; ++i) {
    acc += 0.5 / mm_per_count;
    const int32_t c = static_cast<int32_t>(acc);
    acc -= c;
    AppRig::board().add_encoder_counts(c, c);
    r.run_ms(1);
    serve();
  }
  EXPECT_NEAR(hm::app::app_status().x_mm, 3000, 5);
  for (int i = 0; i < 1500; ++i) {
    r.run_ms(1);
    serve();
  }
  EXPECT_EQ(hm::app::app_status().strips_dropped, 0u);
  ASSERT_GE(first_seq, 0);
  EXPECT_GT(hm::app::app_status().strips_sent, 10u);
  // The unacknowledged strip was resent about every HM_CFG_APP_STRIP_RESEND_MS; acked ones once.
  EXPECT_GE(first_sends, 4);
  for (int seq = 0; seq < 65536; ++seq) {
    if (seq != first_seq) {
      EXPECT_LE(sends[static_cast<size_t>(seq)], 1) << seq;
    }
  }
  proto::StripAck a{};
  a.strip_seq = static_cast<uint16_t>(first_seq);
  r.send(a);
  r.run_ms(20);
  r.clear_frames();
  r.run_ms(HM_CFG_APP_STRIP_RESEND_MS * 2);
  EXPECT_TRUE(r.take(proto::MsgType::GridStrip).empty());
  SimBoard::instance().on_trigger_fall = nullptr;
}

TEST(App, ScrollWaitsForRoomInTheStripQueueUntilNearTheEdge) {
  // The bridge acknowledges nothing (say the link is down). Evicted strips are the only copy of
  // their cells, so the window stops scrolling once the queue is full instead of dropping them;
  // only when the robot gets near the window's edge does it scroll anyway and drop the oldest.
  AppRig r;
  echo_wall(600);
  r.run_ms(500);
  const double mm_per_count =
      M_PI * HM_CFG_APP_WHEEL_DIAMETER_UM / 1000.0 /
      (HM_CFG_APP_COUNTS_PER_MOTOR_REV * HM_CFG_APP_GEAR_NUM / HM_CFG_APP_GEAR_DEN);
  const int32_t cell_mm = HM_CFG_GRID_CELL_MM;
  // Evicted columns carry cells once the trailing edge (half a window behind) reaches the mapped
  // start; past that, one column per queue slot fills the queue and further scrolls must wait.
  const int32_t wait_mm = (static_cast<int32_t>(HM_CFG_GRID_W) / 2 + 2 +
                           static_cast<int32_t>(hm::app::kStripQueueLen) + 4) *
                          cell_mm;
  double acc = 0;
  auto drive_mm = [&](int32_t mm) {
    const int steps = static_cast<int>(mm / 0.5);
    for (int i = 0; i < steps; ++i) {
      acc += 0.5 / mm_per_count;
      const int32_t c = static_cast<int32_t>(acc);
      acc -= c;
      AppRig::board().add_encoder_counts(c, c);
      r.run_ms(1);
    }
  };
  drive_mm(wait_mm);
  EXPECT_EQ(hm::app::app_status().strips_dropped, 0u);
  EXPECT_GT(hm::app::app_status().scrolls_deferred, 0u);
  // Far enough to reach the forced-scroll margin: the window follows and drops the oldest.
  drive_mm(static_cast<int32_t>(HM_CFG_GRID_W) * cell_mm / 2);
  EXPECT_GT(hm::app::app_status().strips_dropped, 0u);
  SimBoard::instance().on_trigger_fall = nullptr;
}

TEST(App, PoseCorrectionAppliesToTheSnapshotTime) {
  AppRig r;
  r.run_ms(250);
  const auto t = r.take(proto::MsgType::Telemetry);
  ASSERT_FALSE(t.empty());
  const auto last = r.decode<proto::Telemetry>(t.back());
  proto::PoseCorrection c{};
  c.time_ms = last.time_ms;
  c.x_mm = 120;
  c.y_mm = -40;
  c.heading_bam = 4096;
  r.send(c);
  r.run_ms(5);
  EXPECT_EQ(hm::app::app_status().x_mm, 120);
  EXPECT_EQ(hm::app::app_status().y_mm, -40);
  EXPECT_EQ(hm::app::app_status().heading_bam, 4096);
  proto::PoseCorrection old{};
  old.time_ms = 1;  // never a snapshot time
  r.send(old);
  r.run_ms(5);
  const auto acks = r.take(proto::MsgType::Ack);
  ASSERT_EQ(acks.size(), 2u);
  EXPECT_EQ(r.decode<proto::Ack>(acks[1]).result, static_cast<uint8_t>(hm::Status::Timeout));
}

TEST(App, ReRegisteringPoseJumpRestartsTheWindowWithoutEvictions) {
  AppRig r;
  echo_wall(600);
  r.run_ms(500);  // cells mapped around the boot origin
  ASSERT_GT(r.take(proto::MsgType::Telemetry).size(), 0u);
  const auto tel = r.take(proto::MsgType::Telemetry);
  const auto last = r.decode<proto::Telemetry>(tel.back());
  proto::PoseCorrection c{};
  c.time_ms = last.time_ms;
  c.x_mm = 3000;  // 60 cells away: more than a quarter window
  c.y_mm = -2000;
  c.heading_bam = 0;
  r.send(c);
  r.run_ms(200);
  EXPECT_EQ(hm::app::app_status().window_restarts, 1u);
  EXPECT_EQ(hm::app::app_status().strips_dropped, 0u);
  EXPECT_TRUE(r.take(proto::MsgType::GridStrip).empty());  // nothing evicted at wrong places
  EXPECT_NEAR(hm::app::app_status().x_mm, 3000, 5);
  // A small correction scrolls as usual and does not restart the window.
  const auto tel2 = r.take(proto::MsgType::Telemetry);
  proto::PoseCorrection c2{};
  c2.time_ms = r.decode<proto::Telemetry>(tel2.back()).time_ms;
  c2.x_mm = 3100;
  c2.y_mm = -2000;
  r.send(c2);
  r.run_ms(200);
  EXPECT_EQ(hm::app::app_status().window_restarts, 1u);
  SimBoard::instance().on_trigger_fall = nullptr;
}

TEST(App, LandmarkCrossingCorrectsPose) {
  AppRig r;
  const hm::Landmark lines[] = {{hm::LandmarkAxis::X, 300, -1000, 1000}};
  ASSERT_EQ(hm::app::app_set_landmarks(lines, 1), hm::Status::Ok);
  // Drive +x at ~0.5 m/s; the odometry over-reads by 10 % (estimate runs ahead of the truth).
  const double mm_per_count =
      M_PI * HM_CFG_APP_WHEEL_DIAMETER_UM / 1000.0 /
      (HM_CFG_APP_COUNTS_PER_MOTOR_REV * HM_CFG_APP_GEAR_NUM / HM_CFG_APP_GEAR_DEN);
  double true_x = 0;
  double counts_acc = 0;
  for (int i = 0; i < 1400; ++i) {
    true_x += 0.5;  // mm per ms
    counts_acc += 0.5 * 1.1 / mm_per_count;
    const int32_t c = static_cast<int32_t>(counts_acc);
    counts_acc -= c;
    AppRig::board().add_encoder_counts(c, c);
    const double sensor_x = true_x + HM_CFG_APP_GROUND_SENSOR_FWD_MM;
    AppRig::board().set_adc(hm::hal::AdcChannel::Ground,
                            std::fabs(sensor_x - 300) <= 10 ? 900 : 100);
    r.run_ms(1);
  }
  EXPECT_EQ(hm::app::app_status().landmark_fixes, 1u);
  // After the crossing (at true x = 240) the estimate was corrected there; it then runs 10 % fast.
  const double expect_x = 240 + (true_x - 240) * 1.1;
  EXPECT_NEAR(hm::app::app_status().x_mm, expect_x, 12.0);
  EXPECT_GT(std::fabs(hm::app::app_status().x_mm - true_x * 1.1), 15.0);  // it did change
}

}  // namespace
