// The firmware app in the reduced configuration (mcu/boards/uno: one sweeping sonar, a small
// on-board window, 8-bit delta sums, no motion executor, no strip restore) on the simulated HAL:
// the board maps on board (sonar -> window -> GridDelta, scrolling -> GridStrip) and refuses what
// the reduced build leaves out (Mode Square, a Goal's final heading, StripRestore).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "../app_rig.hpp"
#include "hm/app/app.hpp"
#include "hm/app/app_config.hpp"
#include "hm/app/delta_tracker.hpp"
#include "hm/core/grid.hpp"
#include "hm/core/himm.hpp"
#include "hm/proto/frame.hpp"
#include "hm/sim/sim_board.hpp"

namespace {

using hm::sim::SimBoard;
namespace proto = hm::proto;

// This binary must really be the reduced build with the on-board map.
static_assert(HM_CFG_MCU_ID == 2 && HM_CFG_APP_REDUCED == 1, "built with the uno board config");
static_assert(HM_CFG_APP_GRID == 1 && HM_CFG_APP_DELTAS == 1, "the reduced build maps on board");
static_assert(HM_CFG_APP_SQUARE == 0 && HM_CFG_APP_STRIP_RESTORE == 0 && HM_CFG_APP_VFH == 0,
              "the reduced build leaves these out");
static_assert(sizeof(hm::app::DeltaSum) == 1, "8-bit delta sums");

using Rig = hm_test::AppRig;
using hm_test::RxFrame;

proto::Mode mode_msg(proto::RobotMode m) {
  proto::Mode msg{};
  msg.mode = static_cast<uint8_t>(m);
  return msg;
}

// The (single, sweeping) sonar sees a wall at @p range_mm in every direction.
void echo_wall(uint16_t range_mm) {
  SimBoard::instance().on_trigger_fall = [range_mm](uint8_t sensor, uint32_t fall_us) {
    const uint32_t width_us = static_cast<uint32_t>(std::lround(range_mm * 2 / 0.34342));
    SimBoard::instance().inject_echo(sensor, fall_us + 450, width_us);
  };
}

double mm_per_count() {
  return M_PI * HM_CFG_APP_WHEEL_DIAMETER_UM / 1000.0 /
         (HM_CFG_APP_COUNTS_PER_MOTOR_REV * HM_CFG_APP_GEAR_NUM / HM_CFG_APP_GEAR_DEN);
}

TEST(ReducedApp, HelloReportsTheOnBoardWindow) {
  Rig r;
  r.collect();
  ASSERT_FALSE(r.frames_.empty());
  ASSERT_EQ(r.frames_[0].type, proto::MsgType::Hello);
  const auto h = Rig::decode<proto::Hello>(r.frames_[0]);
  EXPECT_EQ(std::string(h.board_name, strnlen(h.board_name, sizeof(h.board_name))), "uno");
  EXPECT_EQ(h.mcu_id, 2u);
  EXPECT_EQ(h.sonar_count, 1u);
  EXPECT_EQ(h.grid_w_cells, hm::kGridW);
  EXPECT_EQ(h.grid_h_cells, hm::kGridH);
  EXPECT_GT(h.grid_w_cells, 0u);
}

TEST(ReducedApp, SonarSweepMapsTheWindowAndSendsDeltas) {
  Rig r;
  // The wall must lie inside the window: half an edge from the robot minus the ring radius.
  const uint16_t wall_mm =
      static_cast<uint16_t>(hm::kGridW / 2 * hm::kGridCellMm - HM_CFG_APP_SONAR_RING_MM - 120);
  echo_wall(wall_mm);
  r.run_ms(3000);
  EXPECT_GT(hm::app::app_status().sonar_readings, 10u);
  EXPECT_EQ(hm::app::app_status().sonar_rejected, 0u);
  EXPECT_GT(hm::app::app_status().deltas_sent, 0u);
  const auto deltas = r.take(proto::MsgType::GridDelta);
  ASSERT_FALSE(deltas.empty());
  // Hits near the wall (hit count at least one increment) and free cells between robot and wall.
  int hit = 0, free_near = 0;
  for (const auto& f : deltas) {
    const auto d = Rig::decode<proto::GridDelta>(f);
    ASSERT_LE(d.count, hm::app::kDeltaCells);
    for (uint8_t i = 0; i < d.count; ++i) {
      const int wx = d.origin_x_cells + d.cells[i].cell_index % hm::kGridW;
      const int wy = d.origin_y_cells + d.cells[i].cell_index / hm::kGridW;
      const double dist = std::hypot((wx + 0.5) * hm::kGridCellMm, (wy + 0.5) * hm::kGridCellMm);
      if (d.cells[i].value >= hm::kGridInc &&
          std::fabs(dist - wall_mm - HM_CFG_APP_SONAR_RING_MM) < 2.0 * hm::kGridCellMm) {
        ++hit;
      }
      if (d.cells[i].value == 0 && dist > HM_CFG_APP_SONAR_RING_MM + hm::kGridCellMm &&
          dist < wall_mm) {
        ++free_near;
      }
    }
  }
  EXPECT_GT(hit, 3);
  EXPECT_GT(free_near, 3);
  // The bridge still gets the raw readings too.
  const auto scans = r.take(proto::MsgType::SonarScan);
  ASSERT_FALSE(scans.empty());
  EXPECT_NEAR(Rig::decode<proto::SonarScan>(scans[0]).readings[0].range_mm, wall_mm, 2);
  EXPECT_EQ(r.bad_frames_, 0);
}

TEST(ReducedApp, DrivingEvictsWindowColumnsAsStrips) {
  Rig r;
  echo_wall(250);
  r.run_ms(1000);  // map around the start
  // Drive +x at 0.3 m/s for 4 s: the window (under a metre) scrolls and evicts columns holding
  // the mapped cells. The bridge acks every strip.
  double acc = 0;
  size_t handled = 0;
  int strips = 0, observed_cells = 0;
  for (int i = 0; i < 4000; ++i) {
    acc += 0.3 / mm_per_count();
    const int32_t c = static_cast<int32_t>(acc);
    acc -= c;
    Rig::board().add_encoder_counts(c, c);
    r.run_ms(1);
    for (; handled < r.frames_.size(); ++handled) {
      if (r.frames_[handled].type != proto::MsgType::GridStrip) continue;
      const auto st = Rig::decode<proto::GridStrip>(r.frames_[handled]);
      ++strips;
      EXPECT_EQ(st.axis, static_cast<uint8_t>(proto::StripAxis::Column));
      EXPECT_EQ(st.length_cells, hm::kGridH);
      for (uint8_t k = 0; k < st.length_cells; ++k) {
        const uint8_t b = st.cells_packed[k / 2];
        if (hm::code_observed(static_cast<uint8_t>((k & 1u) ? b >> 4 : b & 0x0Fu)))
          ++observed_cells;
      }
      proto::StripAck a{};
      a.strip_seq = st.strip_seq;
      r.send(a);
    }
  }
  EXPECT_NEAR(hm::app::app_status().x_mm, 1200, 5);
  EXPECT_GT(strips, 10);
  EXPECT_GT(observed_cells, 10);
  EXPECT_EQ(hm::app::app_status().strips_dropped, 0u);
}

TEST(ReducedApp, ModeSquareIsRejectedAndTheModeKept) {
  Rig r;
  r.send(mode_msg(proto::RobotMode::Manual));
  r.send(mode_msg(proto::RobotMode::Square));
  for (int i = 0; i < 5; ++i) {
    r.send(proto::Ping{});
    r.run_ms(200);
  }
  const auto acks = r.acks_of(proto::MsgType::Mode);
  ASSERT_EQ(acks.size(), 2u);
  EXPECT_EQ(acks[0].result, static_cast<uint8_t>(hm::Status::Ok));
  EXPECT_EQ(acks[1].result, static_cast<uint8_t>(hm::Status::Invalid));
  EXPECT_EQ(hm::app::app_status().robot_mode, static_cast<uint8_t>(proto::RobotMode::Manual));
  EXPECT_EQ(Rig::board().motor_left_duty, 0);
  EXPECT_EQ(Rig::board().motor_right_duty, 0);
}

// The reduced image has no self-test (the board's check image has it): the bridge's --check is
// told so by an Invalid Ack and the robot stays as it was.
TEST(ReducedApp, ModeSelfTestIsRejected) {
  Rig r;
  r.send(mode_msg(proto::RobotMode::SelfTest));
  for (int i = 0; i < 5; ++i) {
    r.send(proto::Ping{});
    r.run_ms(200);
  }
  const auto acks = r.acks_of(proto::MsgType::Mode);
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].result, static_cast<uint8_t>(hm::Status::Invalid));
  EXPECT_EQ(hm::app::app_status().robot_mode, static_cast<uint8_t>(proto::RobotMode::Idle));
  EXPECT_TRUE(r.take(proto::MsgType::SelfTestReport).empty());
  EXPECT_EQ(Rig::board().motor_left_duty, 0);
  EXPECT_EQ(Rig::board().motor_right_duty, 0);
}

TEST(ReducedApp, GoalHeadingIsIgnored) {
  Rig r;
  r.send(mode_msg(proto::RobotMode::Goal));
  proto::Goal g{};
  g.x_mm = 40;  // within reach: the full build would only turn to the heading
  g.heading_bam = 16384;
  g.flags = proto::kGoalHasHeading;
  r.send(g);
  double acc_l = 0, acc_r = 0;
  bool turned = false;
  for (int ms = 0; ms < 3000; ++ms) {
    if (ms % 300 == 0) r.send(proto::Ping{});
    const int16_t l = Rig::board().motor_left_duty, rt = Rig::board().motor_right_duty;
    turned = turned || (l < 0 && rt > 0) || (l > 0 && rt < 0);
    acc_l += l / 255.0 * 0.4 / mm_per_count();
    acc_r += rt / 255.0 * 0.4 / mm_per_count();
    const int32_t dl = static_cast<int32_t>(acc_l), dr = static_cast<int32_t>(acc_r);
    acc_l -= dl;
    acc_r -= dr;
    Rig::board().add_encoder_counts(dl, dr);
    r.run_ms(1);
  }
  const auto acks = r.acks_of(proto::MsgType::Goal);
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].result, static_cast<uint8_t>(hm::Status::Ok));
  EXPECT_FALSE(turned);
  EXPECT_NEAR(static_cast<int16_t>(hm::app::app_status().heading_bam), 0, 16384 / 30);
  EXPECT_EQ(hm::app::app_status().waypoint_index, 1u);  // the point itself is reached
  EXPECT_EQ(Rig::board().motor_left_duty, 0);
}

TEST(ReducedApp, StripRestoreIsRejectedAsUnexpected) {
  Rig r;
  r.send(proto::Ping{});
  r.run_ms(20);
  const uint16_t rejected = hm::app::app_status().rx_rejected;
  const uint16_t handled = hm::app::app_status().rx_frames;
  proto::StripRestore s{};
  s.origin_x_cells = static_cast<int16_t>(-hm::kGridW / 2);
  s.origin_y_cells = 0;
  s.axis = static_cast<uint8_t>(proto::StripAxis::Column);
  s.length_cells = hm::kGridH;
  std::memset(s.cells_packed, 0x55, sizeof(s.cells_packed));
  r.send(s);
  r.run_ms(20);
  EXPECT_EQ(hm::app::app_status().rx_rejected, rejected + 1);
  EXPECT_EQ(hm::app::app_status().rx_frames, handled);
  EXPECT_TRUE(r.acks_of(proto::MsgType::StripRestore).empty());
}

// ---- 8-bit block sums ------------------------------------------------------------------------

hm::Status accept_strip(void*, const hm::EvictedStrip&) {
  return hm::Status::Ok;
}

uint16_t block_of(const hm::GridView& g, int16_t x, int16_t y) {
  return static_cast<uint16_t>(g.phys_y(y) / hm::app::kDeltaBlockH * hm::app::kDeltaBlocksX +
                               g.phys_x(x) / hm::app::kDeltaBlockW);
}

// Drains @p t; returns the number of GridDelta messages it produced.
int drain(hm::app::DeltaTracker& t, const hm::GridView& g) {
  proto::GridDelta d{};
  int n = 0;
  while (t.next_delta(g, hm::app::kDeltaBlocks, &d)) ++n;
  return n;
}

TEST(ReducedDeltaTracker, EverySingleCellChangeIsReported) {
  static uint8_t cells[hm::kGridW / 2 * hm::kGridH];
  hm::GridView g(cells, hm::kGridW, hm::kGridH, 3, -5);
  hm::app::DeltaTracker t;
  std::mt19937 rng(7);
  // A scrolled window with random contents, every block already reported.
  ASSERT_EQ(g.scroll_to(5, -2, accept_strip, nullptr), hm::Status::Ok);
  for (int y = g.origin_y(); y < g.origin_y() + hm::kGridH; ++y) {
    for (int x = g.origin_x(); x < g.origin_x() + hm::kGridW; ++x) {
      ASSERT_EQ(g.set_code(static_cast<int16_t>(x), static_cast<int16_t>(y),
                           static_cast<uint8_t>(rng() % (hm::kCodeMax + 1))),
                hm::Status::Ok);
    }
  }
  t.invalidate_all(g);
  drain(t, g);
  ASSERT_EQ(drain(t, g), 0);
  int checked = 0;
  for (int y = g.origin_y(); y < g.origin_y() + hm::kGridH; ++y) {
    for (int x = g.origin_x(); x < g.origin_x() + hm::kGridW; ++x) {
      const int16_t cx = static_cast<int16_t>(x), cy = static_cast<int16_t>(y);
      const uint8_t was = g.code_at(cx, cy);
      for (uint8_t code = 1; code <= hm::kCodeMax; ++code) {
        if (code == was) continue;
        ASSERT_EQ(g.set_code(cx, cy, code), hm::Status::Ok);
        proto::GridDelta d{};
        bool found = false;
        while (t.next_delta(g, hm::app::kDeltaBlocks, &d)) {
          for (uint8_t i = 0; i < d.count; ++i) {
            const int wx = d.origin_x_cells + d.cells[i].cell_index % hm::kGridW;
            const int wy = d.origin_y_cells + d.cells[i].cell_index / hm::kGridW;
            if (wx == x && wy == y && d.cells[i].value == hm::count_from_code(code)) found = true;
          }
        }
        ASSERT_TRUE(found) << x << "," << y << " " << int(was) << " -> " << int(code) << " block "
                           << block_of(g, cx, cy);
        ++checked;
        ASSERT_EQ(g.set_code(cx, cy, was), hm::Status::Ok);
        drain(t, g);
      }
    }
  }
  EXPECT_GT(checked, hm::kGridW * hm::kGridH * 9);
}

TEST(ReducedDeltaTracker, RayLikeMultiCellChangesAreRarelyMissed) {
  // A sonar ray lowers a run of cells of one block column by one count (pass-through) between two
  // checks. The low byte of the 16-bit hash alone misses ~12% of these; the stored sum must stay
  // near the 1/256 floor of any 8-bit checksum.
  static uint8_t cells[hm::kGridW / 2 * hm::kGridH];
  hm::GridView g(cells, hm::kGridW, hm::kGridH, 0, 0);
  hm::app::DeltaTracker t;
  std::mt19937 rng(3);
  int trials = 0, missed = 0;
  for (int k = 0; k < 20000; ++k) {
    const int16_t bx = static_cast<int16_t>(rng() % hm::app::kDeltaBlocksX * hm::app::kDeltaBlockW);
    const int16_t by = static_cast<int16_t>(rng() % hm::app::kDeltaBlocksY * hm::app::kDeltaBlockH);
    for (int16_t y = by; y < by + hm::app::kDeltaBlockH; ++y) {
      for (int16_t x = bx; x < bx + hm::app::kDeltaBlockW; ++x) {
        ASSERT_EQ(g.set_code(x, y, static_cast<uint8_t>(2 + rng() % (hm::kCodeMax - 1))),
                  hm::Status::Ok);
      }
    }
    drain(t, g);
    const int16_t col = static_cast<int16_t>(bx + static_cast<int>(rng() % hm::app::kDeltaBlockW));
    const int first = static_cast<int>(rng() % hm::app::kDeltaBlockH);
    const int len = 2 + static_cast<int>(rng() % (hm::app::kDeltaBlockH - 1));
    bool changed = false;
    for (int y = by + first; y < by + hm::app::kDeltaBlockH && y < by + first + len; ++y) {
      const uint8_t c = g.code_at(col, static_cast<int16_t>(y));
      ASSERT_EQ(g.set_code(col, static_cast<int16_t>(y), static_cast<uint8_t>(c - 1)),
                hm::Status::Ok);
      changed = true;
    }
    if (!changed) continue;
    ++trials;
    if (drain(t, g) == 0) ++missed;
  }
  ASSERT_GT(trials, 10000);
  std::printf("8-bit sums: %d of %d ray-like changes missed\n", missed, trials);
  EXPECT_LT(static_cast<double>(missed) / trials, 0.01) << missed << " of " << trials;
}

}  // namespace
