// Landmark correction with synthetic crossings: a robot drives straight over tape lines, the
// ground sensor reading is generated from the TRUE sensor position, the detector sees an odometry
// estimate with a known offset; the correction must recover that offset.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "hm/core/landmark.hpp"

namespace {

constexpr double kTapeHalfWidthMm = 10.0;  // 20 mm tape
constexpr uint16_t kFloorAdc = 200;
constexpr uint16_t kTapeAdc = 800;

hm::LandmarkConfig base_config() {
  hm::LandmarkConfig c{};
  c.on_adc = 600;
  c.off_adc = 400;
  c.tape_reads_high = true;
  c.debounce_samples = 2;
  c.gate_mm = 100;
  c.max_span_mm = 80;
  c.sensor_fwd_mm = 0;
  c.sensor_left_mm = 0;
  return c;
}

// Distance from a point to the tape centre line of landmark lm, or a big number off its extent.
bool on_tape(const hm::Landmark& lm, double x, double y) {
  const bool is_x = lm.axis == hm::LandmarkAxis::X;
  const double across = is_x ? x : y, along = is_x ? y : x;
  return std::fabs(across - lm.coord_mm) <= kTapeHalfWidthMm && along >= lm.from_mm &&
         along <= lm.to_mm;
}

struct Drive {
  double x0, y0, heading_rad;  // true start pose
  double length_mm;
  double step_mm;             // distance between samples
  double err_x_mm, err_y_mm;  // estimate = truth + error
  std::vector<int> spikes;    // sample indices whose reading is flipped (glitches)
};

struct Result {
  std::vector<hm::LandmarkEvent> events;
  std::vector<hm::LandmarkCorrection> corrections;
};

Result run_drive(hm::LandmarkDetector& det, const hm::LandmarkConfig& cfg,
                 const std::vector<hm::Landmark>& table, const Drive& d) {
  Result r;
  const double c = std::cos(d.heading_rad), s = std::sin(d.heading_rad);
  const auto heading_bam = static_cast<uint16_t>(
      static_cast<int64_t>(std::llround(d.heading_rad * 65536.0 / (2 * M_PI))) & 0xFFFF);
  const int n = static_cast<int>(d.length_mm / d.step_mm);
  for (int i = 0; i <= n; ++i) {
    const double x = d.x0 + c * i * d.step_mm, y = d.y0 + s * i * d.step_mm;
    const double sx = x + c * cfg.sensor_fwd_mm - s * cfg.sensor_left_mm;
    const double sy = y + s * cfg.sensor_fwd_mm + c * cfg.sensor_left_mm;
    bool tape = false;
    for (const auto& lm : table) tape = tape || on_tape(lm, sx, sy);
    for (int k : d.spikes) tape = (k == i) ? !tape : tape;
    hm::LandmarkCorrection corr{};
    const auto ev =
        det.update(tape ? kTapeAdc : kFloorAdc, static_cast<int32_t>(std::lround(x + d.err_x_mm)),
                   static_cast<int32_t>(std::lround(y + d.err_y_mm)), heading_bam, &corr);
    if (ev != hm::LandmarkEvent::None) {
      r.events.push_back(ev);
      r.corrections.push_back(corr);
    }
  }
  return r;
}

TEST(Landmark, CrossingCorrectsYOffset) {
  const std::vector<hm::Landmark> table = {{hm::LandmarkAxis::Y, 1000, -5000, 5000},
                                           {hm::LandmarkAxis::Y, 1500, -5000, 5000}};
  for (double err : {-60.0, -37.0, 0.0, 12.0, 55.0}) {
    const auto cfg = base_config();
    hm::LandmarkDetector det(cfg, table.data(), static_cast<uint8_t>(table.size()));
    // Drive north (+y) from y=800 to 1200 at x=300: crosses y=1000 only.
    const Result r = run_drive(det, cfg, table, {300, 800, M_PI / 2, 400, 3, 0, err, {}});
    ASSERT_EQ(r.events.size(), 1u) << err;
    ASSERT_EQ(r.events[0], hm::LandmarkEvent::Corrected);
    EXPECT_EQ(r.corrections[0].axis, hm::LandmarkAxis::Y);
    EXPECT_EQ(r.corrections[0].landmark_index, 0u);
    // Sampling every 3 mm locates each edge to within one step; the midpoint to within 3 mm.
    EXPECT_NEAR(r.corrections[0].delta_mm, -err, 3.0) << err;
    EXPECT_EQ(det.accepted(), 1u);
  }
}

TEST(Landmark, CrossingXLineBackwardsWithSensorOffset) {
  const std::vector<hm::Landmark> table = {{hm::LandmarkAxis::X, -400, -1000, 1000}};
  auto cfg = base_config();
  cfg.sensor_fwd_mm = 80;
  cfg.sensor_left_mm = -30;
  hm::LandmarkDetector det(cfg, table.data(), 1);
  // Heading 180 deg (driving -x) from x=0 to x=-700, with a +45 mm x error and 20 mm y error.
  const Result r = run_drive(det, cfg, table, {0, 100, M_PI, 700, 2, 45, 20, {}});
  ASSERT_EQ(r.events.size(), 1u);
  ASSERT_EQ(r.events[0], hm::LandmarkEvent::Corrected);
  EXPECT_EQ(r.corrections[0].axis, hm::LandmarkAxis::X);
  EXPECT_NEAR(r.corrections[0].delta_mm, -45, 2.5);
}

TEST(Landmark, DiagonalCrossing) {
  const std::vector<hm::Landmark> table = {{hm::LandmarkAxis::Y, 0, -1000, 1000}};
  const auto cfg = base_config();
  hm::LandmarkDetector det(cfg, table.data(), 1);
  // 40 deg from the line: the tape is 31 mm long along the path, midpoint still on the line.
  const double a = 40 * M_PI / 180;
  const Result r = run_drive(det, cfg, table, {-200, -200 * std::tan(a), a, 400, 2, -25, 30, {}});
  ASSERT_EQ(r.events.size(), 1u);
  ASSERT_EQ(r.events[0], hm::LandmarkEvent::Corrected);
  EXPECT_NEAR(r.corrections[0].delta_mm, -30, 2.5);
}

TEST(Landmark, OutsideGateIsRejected) {
  const std::vector<hm::Landmark> table = {{hm::LandmarkAxis::Y, 1000, -5000, 5000}};
  const auto cfg = base_config();
  hm::LandmarkDetector det(cfg, table.data(), 1);
  const Result r = run_drive(det, cfg, table, {0, 800, M_PI / 2, 400, 3, 0, 130, {}});
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0], hm::LandmarkEvent::NoneInGate);
  EXPECT_EQ(det.rejected(), 1u);
  EXPECT_EQ(det.accepted(), 0u);
}

TEST(Landmark, TwoLinesInGateAreAmbiguous) {
  // Lines 150 mm apart, gate 100: estimate 70 mm off puts both within the gate.
  const std::vector<hm::Landmark> table = {{hm::LandmarkAxis::Y, 1000, -5000, 5000},
                                           {hm::LandmarkAxis::Y, 1150, -5000, 5000}};
  const auto cfg = base_config();
  hm::LandmarkDetector det(cfg, table.data(), 2);
  // True crossing of y=1000 only (stop before 1150), estimate +70 -> 1070: 70 from one, 80 from
  // other.
  const Result r = run_drive(det, cfg, table, {0, 900, M_PI / 2, 200, 2, 0, 70, {}});
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0], hm::LandmarkEvent::Ambiguous);
  // With a small error, only the true line is in the gate... if the gate is narrower than half
  // the spacing (here 70 < 75), the same crossing is accepted as the right line.
  auto narrow = cfg;
  narrow.gate_mm = 70;
  hm::LandmarkDetector det2(narrow, table.data(), 2);
  const Result r2 = run_drive(det2, narrow, table, {0, 900, M_PI / 2, 200, 2, 0, 30, {}});
  ASSERT_EQ(r2.events.size(), 1u);
  ASSERT_EQ(r2.events[0], hm::LandmarkEvent::Corrected);
  EXPECT_EQ(r2.corrections[0].landmark_index, 0u);
}

TEST(Landmark, SegmentExtentSelectsLandmark) {
  // Two y=const segments at the same y but different x ranges, plus a y line elsewhere.
  const std::vector<hm::Landmark> table = {{hm::LandmarkAxis::Y, 500, 0, 1000},
                                           {hm::LandmarkAxis::Y, 560, 2000, 3000}};
  const auto cfg = base_config();
  hm::LandmarkDetector det(cfg, table.data(), 2);
  const Result r = run_drive(det, cfg, table, {2500, 400, M_PI / 2, 300, 2, 0, -20, {}});
  ASSERT_EQ(r.events.size(), 1u);
  ASSERT_EQ(r.events[0], hm::LandmarkEvent::Corrected);
  EXPECT_EQ(r.corrections[0].landmark_index, 1u);
  EXPECT_NEAR(r.corrections[0].delta_mm, 20, 2.5);
}

TEST(Landmark, DrivingAlongTapeIsRejected) {
  const std::vector<hm::Landmark> table = {{hm::LandmarkAxis::Y, 0, -1000, 1000}};
  const auto cfg = base_config();
  hm::LandmarkDetector det(cfg, table.data(), 1);
  // Start on the tape line heading +x, leave the segment's end at x = 1000.
  const Result r = run_drive(det, cfg, table, {-100, 0, 0, 1300, 5, 0, 0, {}});
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0], hm::LandmarkEvent::AlongLine);
}

TEST(Landmark, GlitchesShorterThanDebounceAreIgnored) {
  const std::vector<hm::Landmark> table = {{hm::LandmarkAxis::Y, 1000, -5000, 5000}};
  auto cfg = base_config();
  cfg.debounce_samples = 3;
  hm::LandmarkDetector det(cfg, table.data(), 1);
  // Single- and double-sample spikes before the line and inside the tape (samples every 2 mm
  // from y=910: the tape, y in [990, 1010], is samples 40..50).
  const Result r =
      run_drive(det, cfg, table, {0, 910, M_PI / 2, 200, 2, 0, 15, {5, 20, 21, 44, 45}});
  ASSERT_EQ(r.events.size(), 1u);
  ASSERT_EQ(r.events[0], hm::LandmarkEvent::Corrected);
  EXPECT_NEAR(r.corrections[0].delta_mm, -15, 2.5);
}

TEST(Landmark, HysteresisKeepsStateBetweenThresholds) {
  const std::vector<hm::Landmark> table = {{hm::LandmarkAxis::Y, 0, -1000, 1000}};
  auto cfg = base_config();
  cfg.debounce_samples = 1;
  hm::LandmarkDetector det(cfg, table.data(), 1);
  hm::LandmarkCorrection c{};
  EXPECT_EQ(det.update(500, 0, -10, 16384, &c), hm::LandmarkEvent::None);  // between: stays off
  EXPECT_FALSE(det.on_tape());
  det.update(600, 0, -5, 16384, &c);  // reaches on_adc
  EXPECT_TRUE(det.on_tape());
  det.update(450, 0, 0, 16384, &c);  // between thresholds: stays on
  EXPECT_TRUE(det.on_tape());
  EXPECT_EQ(det.update(399, 0, 5, 16384, &c), hm::LandmarkEvent::Corrected);
  EXPECT_FALSE(det.on_tape());
  EXPECT_EQ(c.delta_mm, 0);  // midpoint of -5 and 5
}

TEST(Landmark, DarkTapePolarity) {
  const std::vector<hm::Landmark> table = {{hm::LandmarkAxis::X, 0, -1000, 1000}};
  auto cfg = base_config();
  cfg.tape_reads_high = false;
  cfg.on_adc = 300;
  cfg.off_adc = 500;
  cfg.debounce_samples = 1;
  hm::LandmarkDetector det(cfg, table.data(), 1);
  hm::LandmarkCorrection c{};
  det.update(900, -20, 0, 0, &c);
  det.update(250, -8, 0, 0, &c);
  EXPECT_TRUE(det.on_tape());
  EXPECT_EQ(det.update(700, 12, 0, 0, &c), hm::LandmarkEvent::Corrected);
  EXPECT_EQ(c.delta_mm, -2);
}

TEST(Landmark, SensorPositionMatchesDouble) {
  auto cfg = base_config();
  cfg.sensor_fwd_mm = 123;
  cfg.sensor_left_mm = -45;
  const hm::Landmark lm{hm::LandmarkAxis::X, 0, 0, 0};
  hm::LandmarkDetector det(cfg, &lm, 1);
  for (uint32_t h = 0; h < 65536; h += 997) {
    int32_t sx = 0, sy = 0;
    det.sensor_position(1000, -2000, static_cast<uint16_t>(h), &sx, &sy);
    const double a = h * 2 * M_PI / 65536;
    EXPECT_NEAR(sx, 1000 + 123 * std::cos(a) + 45 * std::sin(a), 1.0) << h;
    EXPECT_NEAR(sy, -2000 + 123 * std::sin(a) - 45 * std::cos(a), 1.0) << h;
  }
}

}  // namespace
