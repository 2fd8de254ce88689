// Cycle benchmark of the mapping core on the ATmega2560, run in simavr by tools/avr-cycles.
//
// Protocol (I/O writes the harness watches; simavr counts cycles exactly):
//   GPIOR2 <- label characters, '\0' ends the label of what follows
//   GPIOR0 <- 1 segment begins, 2 segment ends, 3 a 32-bit value follows on GPIOR1 (LSB first),
//             0xFF benchmark finished
// A value right after a segment end is that segment's unit count (cells, rays, ...); the harness
// sums segments by label and prints cycles per unit. Anything set up outside begin/end is free.
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/pgmspace.h>
#include <avr/sleep.h>
#include <string.h>

#include "hm/core/arbiter.hpp"
#include "hm/core/behaviour.hpp"
#include "hm/core/config.hpp"
#include "hm/core/grid.hpp"
#include "hm/core/grid_trace.hpp"
#include "hm/core/kinematics.hpp"
#include "hm/core/sonar_ray.hpp"
#include "hm/core/vfh.hpp"
#include "hm/proto/frame.hpp"
#include "hm/proto/messages.hpp"

extern const uint8_t kGoldenTrace[] PROGMEM;
extern const size_t kGoldenTraceLen;

namespace {

hm::Grid<96, 96> g_grid;
/// The behaviours' ring of 8 sonars at 45 deg (BehaviourInputs::bearing_bam is an HM_FLASH table).
const int16_t kRingBearingBam[8] HM_FLASH = {0, 8192, 16384, 24576, -32768, -24576, -16384, -8192};
hm::Vfh g_vfh;

void label(const char* s) {
  while (*s) GPIOR2 = static_cast<uint8_t>(*s++);
  GPIOR2 = 0;
}
inline void begin() {
  GPIOR0 = 1;
}
inline void end() {
  GPIOR0 = 2;
}
void value(uint32_t v) {
  GPIOR0 = 3;
  for (uint8_t i = 0; i < 4; ++i) {
    GPIOR1 = static_cast<uint8_t>(v);
    v >>= 8;
  }
}

hm::Status accept_strip(void*, const hm::EvictedStrip&) {
  return hm::Status::Ok;
}

// Endpoint of an n-cell ray at angle a: the major axis spans exactly n - 1 cells.
void ray_delta(hm::bam16_t a, uint8_t n, int16_t& dx, int16_t& dy) {
  const int32_t c = hm::cos_q15(a);
  const int32_t s = hm::sin_q15(a);
  const int32_t m = (c < 0 ? -c : c) > (s < 0 ? -s : s) ? (c < 0 ? -c : c) : (s < 0 ? -s : s);
  const int32_t len = n - 1;
  dx = static_cast<int16_t>((c * len * 2 / m + (c >= 0 ? 1 : -1)) / 2);
  dy = static_cast<int16_t>((s * len * 2 / m + (s >= 0 ? 1 : -1)) / 2);
}

void bench_rays() {
  hm::GridView& g = g_grid.view();
  // Rays of 80 cells at 360 angles (1 degree apart), centred in the window.
  for (uint16_t deg = 0; deg < 360; ++deg) {
    int16_t dx, dy;
    ray_delta(hm::bam_from_deg(deg), 80, dx, dy);
    const int16_t x0 = static_cast<int16_t>(48 - dx / 2);
    const int16_t y0 = static_cast<int16_t>(48 - dy / 2);
    uint16_t cells = 0;
    label("ray80");
    begin();
    hm::ray_update(g, x0, y0, static_cast<int16_t>(x0 + dx), static_cast<int16_t>(y0 + dy),
                   hm::RayEnd::Hit, &cells);
    end();
    value(cells);
  }
}

void bench_sonar_reading() {
  // Whole sonar_update (pose, trig, cell conversion, walk) for 3950 mm readings (80 cells) from
  // the window's corner cell (8, 8), 91 directions over the first quadrant.
  hm::GridView& g = g_grid.view();
  hm::SonarStats stats{};
  const hm::SonarMount mount = hm::make_sonar_mount(0, 0, 0);
  for (uint16_t deg = 0; deg <= 90; ++deg) {
    const hm::PoseMm pose{8 * 50 + 25, 8 * 50 + 25, hm::bam_from_deg(deg)};
    const hm::RangeSample r{3950, hm::Status::Ok};
    const uint32_t before = stats.cells;
    label("sonar_update 3950mm");
    begin();
    hm::sonar_update(g, hm::make_pose_frame(pose), mount, r, hm::kDefaultSonarModel, stats);
    end();
    value(stats.cells - before);
  }
}

hm::SonarMount g_mounts[8];

// One reading from each of the 8 ring sonars at one pose (the frame trig is part of the cost).
void sweep(const hm::PoseMm& pose, hm::SonarStats& stats) {
  static const uint16_t kRanges[8] = {2000, 1500, 2400, 900, 3000, 1200, 2200, 1800};
  const hm::PoseFrame frame = hm::make_pose_frame(pose);
  for (uint8_t i = 0; i < 8; ++i) {
    const hm::RangeSample r{kRanges[i], hm::Status::Ok};
    hm::sonar_update(g_grid.view(), frame, g_mounts[i], r, hm::kDefaultSonarModel, stats);
  }
}

void bench_sweep_vfh() {
  hm::GridView& g = g_grid.view();
  const hm::PoseMm pose{48 * 50 + 25, 48 * 50 + 25, 4000};
  hm::SonarStats stats{};
  hm::VfhResult out{};
  for (uint8_t rep = 0; rep < 4; ++rep) {
    uint32_t before = stats.cells;
    label("sweep8");
    begin();
    sweep(pose, stats);
    end();
    value(stats.cells - before);
    label("vfh");
    begin();
    g_vfh.evaluate(g, 48, 48, 0, pose.heading_bam, hm::kDefaultVfhParams, out);
    end();
    value(1);
    before = stats.cells;
    label("sweep8+vfh");
    begin();
    sweep(pose, stats);
    g_vfh.evaluate(g, 48, 48, 0, pose.heading_bam, hm::kDefaultVfhParams, out);
    end();
    value(1);
  }
}

void bench_window() {
  hm::GridView& g = g_grid.view();
  label("decay 96x96");
  begin();
  g.decay();
  end();
  value(static_cast<uint32_t>(g.width()) * g.height());
  for (uint8_t i = 0; i < 4; ++i) {
    label("scroll 1 column");
    begin();
    g.scroll_to(static_cast<int16_t>(g.origin_x() + 1), g.origin_y(), &accept_strip, nullptr);
    end();
    value(1);
  }
}

// One control tick of the firmware's control task, from the core's parts: odometry from an
// encoder delta, every behaviour of the table, and the arbitration (the app adds only copying).
void bench_control_tick() {
  static constexpr hm::DriveGeometry kGeom = {
      HM_CFG_APP_WHEEL_DIAMETER_UM, HM_CFG_APP_WHEEL_BASE_UM, HM_CFG_APP_COUNTS_PER_MOTOR_REV,
      HM_CFG_APP_GEAR_NUM, HM_CFG_APP_GEAR_DEN};
  static constexpr hm::OdometryParams kOdo = hm::make_odometry_params(kGeom);
  hm::Odometry odo(kOdo);
  hm::Arbiter<hm::kBehaviourCount> arb;
  hm::behaviours_init(arb);
  hm::BehaviourState st;
  hm::behaviour_state_reset(st);
  uint16_t range_mm[8];
  for (uint8_t i = 0; i < 8; ++i) range_mm[i] = static_cast<uint16_t>(600u + 137u * i);
  hm::BehaviourInputs in{};
  in.range_mm = range_mm;
  in.bearing_bam = kRingBearingBam;  // in flash, as BehaviourInputs wants
  in.sonar_count = 8;
  in.goal_valid = true;
  in.goal_seq = 1;
  in.goal_x_mm = 2000;
  in.goal_y_mm = 1500;
  in.vfh_valid = true;
  in.vfh_heading_bam = 3000;
  label("control tick");
  for (uint16_t k = 0; k < 50; ++k) {
    begin();
    odo.update(3, 4);
    const hm::PoseMm p{hm::pose_x_mm(odo.pose()), hm::pose_y_mm(odo.pose()),
                       hm::heading_bam(odo.pose())};
    in.x_mm = p.x_mm;
    in.y_mm = p.y_mm;
    in.heading_bam = p.heading_bam;
    hm::behaviours_step(hm::kDefaultBehaviourConfig, in, static_cast<uint32_t>(k) * 20u,
                        hm::DriveMode::Goal, st, arb);
    volatile hm::MotorCmd out = arb.prioritize();
    (void)out;
    end();
  }
  value(50);
}

// Encoding one Telemetry frame (COBS, CRC-16, header) and one full GridStrip frame.
void bench_frame_encode() {
  static uint8_t buf[hm::proto::kMaxWireFrameBytes];
  hm::proto::FrameEncoder enc;
  hm::proto::Telemetry t{};
  t.time_ms = 123456;
  t.x_mm = 1234;
  t.y_mm = -567;
  t.heading_bam = 40000;
  hm::proto::GridStrip g{};
  g.length_cells = 80;
  for (uint8_t i = 0; i < 40; ++i) g.cells_packed[i] = static_cast<uint8_t>(0x21 + i);
  size_t n = 0;
  label("frame encode");
  for (uint8_t k = 0; k < 16; ++k) {
    t.time_ms += 100;
    begin();
    enc.encode(t, buf, sizeof buf, &n);
    end();
  }
  value(16);
  label("frame encode strip");
  for (uint8_t k = 0; k < 4; ++k) {
    begin();
    enc.encode(g, buf, sizeof buf, &n);
    end();
  }
  value(4);
}

void bench_golden() {
  uint8_t chunk[32];
  hm::TraceReplay replay(g_grid.view());
  label("golden replay");
  begin();
  for (size_t off = 0; off < kGoldenTraceLen; off += sizeof chunk) {
    const size_t n = kGoldenTraceLen - off < sizeof chunk ? kGoldenTraceLen - off : sizeof chunk;
    memcpy_P(chunk, kGoldenTrace + off, n);
    replay.feed(chunk, n);
  }
  end();
  value(static_cast<uint32_t>(kGoldenTraceLen));
  label("golden-hash");
  value(replay.finish());
}

}  // namespace

int main() {
  for (uint8_t i = 0; i < 8; ++i) g_mounts[i] = hm::trace_ring_mount(i);
  label("empty");
  begin();
  end();
  value(1);
  {
    volatile hm::bam16_t a = 1234;
    label("sin_q15");
    begin();
    volatile int16_t v = hm::sin_q15(a);
    end();
    value(1);
    (void)v;
    hm::VfhResult out{};
    label("vfh (empty window)");
    begin();
    g_vfh.evaluate(g_grid.view(), 48, 48, 0, 0, hm::kDefaultVfhParams, out);
    end();
    value(1);
    uint16_t cells = 0;
    label("ray 34 cells");
    begin();
    hm::ray_update(g_grid.view(), 48, 48, 82, 60, hm::RayEnd::Hit, &cells);
    end();
    value(cells);
  }
  {
    hm::SonarStats st{};
    const hm::PoseFrame f = hm::make_pose_frame(hm::PoseMm{48 * 50 + 25, 48 * 50 + 25, 4000});
    const hm::SonarMount m = hm::make_sonar_mount(100, 0, 0);
    label("sonar_update 100mm");
    begin();
    hm::sonar_update(g_grid.view(), f, m, hm::RangeSample{100, hm::Status::Ok},
                     hm::kDefaultSonarModel, st);
    end();
    value(st.cells);
    label("sonar_update rejected");
    begin();
    hm::sonar_update(g_grid.view(), f, m, hm::RangeSample{5, hm::Status::Ok},
                     hm::kDefaultSonarModel, st);
    end();
    value(1);
    uint16_t cells = 0;
    label("ray 2 cells");
    begin();
    hm::ray_update(g_grid.view(), 48, 48, 50, 49, hm::RayEnd::Hit, &cells);
    end();
    value(cells);
  }
  bench_rays();
  bench_sonar_reading();
  bench_sweep_vfh();
  bench_window();
  bench_control_tick();
  bench_frame_encode();
  bench_golden();
  GPIOR0 = 0xFF;
  cli();
  sleep_cpu();
  for (;;) {
  }
}
