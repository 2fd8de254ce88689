// Firmware app, mapping side: sonar schedule -> range slots + HIMM grid + SonarScan batches; the
// window following the robot (evicted strips into the StripQueue); VFH; strip and delta traffic.
#include <string.h>

#include "app_state.hpp"
#include "hm/core/flash.hpp"
#include "hm/core/util.hpp"

namespace hm {
namespace app {
namespace {

void bump(uint16_t& c) {
  if (c != 0xFFFFu) ++c;
}

#if HM_CFG_APP_GRID
uint8_t g_cells[kGridW / 2u * kGridH];
GridView g_view(g_cells, kGridW, kGridH);
HM_NOINIT StripQueue g_strips;  // survives a watchdog reset: strip_queue.hpp

Status strip_sink(void* /*ctx*/, const EvictedStrip& strip) {
  uint16_t dropped_seq = 0;
  if (strips().push(strip, &dropped_seq) == Status::Full) {
    bump(g_app.status.strips_dropped);
    post_event(proto::EventId::StripDropped, dropped_seq);
  }
  return Status::Ok;  // never block the scroll (see strip_queue.hpp)
}

/// Mount of the sensor that produced a reading with bearing @p bearing_bam: kSonarRingMm from the
/// ring's centre (or the servo's axis) at kSonarOrigin*Mm, looking outwards (SonarMounts on the
/// wire says the same to the bridge).
SonarMount mount_for(int16_t bearing_bam) {
  const bam16_t a = static_cast<bam16_t>(bearing_bam);
  return make_sonar_mount(static_cast<int16_t>(kSonarOriginXMm + mul_q15(kSonarRingMm, cos_q15(a))),
                          static_cast<int16_t>(kSonarOriginYMm + mul_q15(kSonarRingMm, sin_q15(a))),
                          a);
}

#endif  // HM_CFG_APP_GRID
#if HM_CFG_APP_DELTAS
/// Blocks checked per next_delta() call.
constexpr uint16_t kDeltaScanBlocks = kDeltaBlocks / 4u > 0 ? kDeltaBlocks / 4u : 1u;
#endif

/// The sonar schedule and driver limits (HM_FLASH copies of the core's defaults: read with
/// flash_read(); the core's constexpr objects stay unreferenced at run time, so not in SRAM).
constexpr SonarScheduleConfig kAppSonarSchedule HM_FLASH =
    kSonarSweep ? kSweepScheduleDefaults : kRingScheduleDefaults;
constexpr Hcsr04Config kAppHcsr04 HM_FLASH = kHcsr04Defaults;

uint8_t slot_of(const BearingReading& r) {
  if (!kSonarSweep) return r.reading.sensor < kRangeSlots ? r.reading.sensor : 0;
  const int32_t k = (static_cast<int32_t>(r.bearing_bam) - kSweepScheduleDefaults.sweep_min_bam +
                     kSweepScheduleDefaults.sweep_step_bam / 2) /
                    kSweepScheduleDefaults.sweep_step_bam;
  return static_cast<uint8_t>(clamp<int32_t>(k, 0, kRangeSlots - 1));
}

}  // namespace

#if HM_CFG_APP_GRID
GridView& grid() {
  return g_view;
}

StripQueue& strips() {
  return g_strips;
}
#endif

void map_init(uint32_t now_us) {
  App& a = g_app;
#if HM_CFG_APP_GRID
  const PoseMm p = current_pose();
  g_view = GridView(g_cells, kGridW, kGridH, static_cast<int16_t>(cell_of_mm(p.x_mm) - kGridW / 2),
                    static_cast<int16_t>(cell_of_mm(p.y_mm) - kGridH / 2));
  a.status.strips_continued = strips().restore(a.boot.reset_cause_flags);
#endif
#if HM_CFG_APP_DELTAS
  a.deltas.reset();
#endif
  // init() resets every field a reading depends on, in place (a SonarScheduler() temporary assigned
  // here was the deepest frame of the Uno's stack).
  a.sonar.init(flash_read(kAppSonarSchedule), flash_read(kAppHcsr04), sound_speed_from_temp(200),
               now_us);
  memset(&a.sonar_stats, 0, sizeof(a.sonar_stats));
  a.scan.count = 0;
#if HM_CFG_APP_VFH
  a.vfh.reset();
#endif
}

void map_poll_sonar(uint32_t now_us) {
  App& a = g_app;
  a.sonar.poll(now_us);
  BearingReading r;
  while (a.sonar.take(&r)) {
    const uint8_t slot = slot_of(r);
    a.range_mm[slot] = r.reading.status == Status::Ok ? r.reading.range_mm : kRangeNoEcho;
    a.range_ms[slot] = static_cast<uint16_t>(a.now_ms);
#if HM_CFG_APP_SELFTEST
    a.self_test.on_reading(r.reading.sensor, r.reading.status, r.reading.range_mm);
#endif

    const PoseMm p = current_pose();
#if HM_CFG_APP_GRID
    const Status s = sonar_update(g_view, make_pose_frame(p), mount_for(r.bearing_bam),
                                  RangeSample{r.reading.range_mm, r.reading.status},
                                  kDefaultSonarModel, a.sonar_stats);
#else
    // No on-board map: the same range checks, the bridge maps from the SonarScan stream.
    const Status s = r.reading.status == Status::Ok || r.reading.status == Status::NoEcho
                         ? Status::Ok
                         : r.reading.status;
#endif
    if (s == Status::Ok) {
      bump(a.status.sonar_readings);
    } else {
      bump(a.status.sonar_rejected);
    }

    if (a.scan.count == 0) {
      a.scan.time_ms = a.now_ms;
      a.scan.pose = p;
    }
    proto::SonarReading& out = a.scan.readings[a.scan.count++];
    out.sensor_index = kSonarSweep ? slot : r.reading.sensor;
    out.range_mm = r.reading.range_mm;
    out.status = static_cast<uint8_t>(r.reading.status);
    if (a.scan.count == kScanReadings) map_flush_scan();
  }
  if (a.scan.count > 0 && a.now_ms - a.scan.time_ms >= kScanMaxAgeMs) map_flush_scan();
}

void map_flush_scan() {
  App& a = g_app;
  if (a.scan.count == 0) return;
  if (!send_mounts_if_due()) {
    a.scan.count = 0;  // the bridge could not map it before the mounts: dropped like a full UART's
    bump(a.status.tx_dropped);
    return;
  }
  // Written from the batch itself: a proto::SonarScan (16 readings) would be 70 B of stack.
  link_send_payload(
      proto::MsgType::SonarScan,
      [](proto::Writer& w, const void* batch) {
        const ScanBatch& b = *static_cast<const ScanBatch*>(batch);
        proto::write_sonar_scan(w, b.time_ms, b.pose.x_mm, b.pose.y_mm, b.pose.heading_bam, b.count,
                                b.readings);
      },
      &a.scan);  // dropped (and counted) when the UART is full: scans are not retransmitted
  a.scan.count = 0;
}

void map_after_pose_jump() {
#if HM_CFG_APP_GRID
  App& a = g_app;
  const PoseMm p = current_pose();
  const int16_t cx = cell_of_mm(p.x_mm);
  const int16_t cy = cell_of_mm(p.y_mm);
  const int16_t off_x = static_cast<int16_t>(cx - (g_view.origin_x() + kGridW / 2));
  const int16_t off_y = static_cast<int16_t>(cy - (g_view.origin_y() + kGridH / 2));
  const int16_t limit = static_cast<int16_t>(kGridW < kGridH ? kGridW / 4 : kGridH / 4);
  if (off_x <= limit && off_x >= -limit && off_y <= limit && off_y >= -limit) return;
  // A jump this large is a re-registration (after a reset the bridge moves the new boot's origin
  // to where the robot really is): what the window holds was mapped in the frame the correction
  // replaced, so it is discarded rather than evicted as strips at wrong places, and the window
  // restarts around the robot ("never observed", refilled by new readings).
  memset(g_cells, 0, sizeof(g_cells));
  g_view = GridView(g_cells, kGridW, kGridH, static_cast<int16_t>(cx - kGridW / 2),
                    static_cast<int16_t>(cy - kGridH / 2));
#if HM_CFG_APP_DELTAS
  a.deltas.reset();
#endif
#if HM_CFG_APP_VFH
  a.vfh.reset();
#endif
  bump(a.status.window_restarts);
#endif
}

void map_follow_and_vfh() {
  App& a = g_app;
#if HM_CFG_APP_GRID
  const PoseMm p = current_pose();
  const int16_t cx = cell_of_mm(p.x_mm);
  const int16_t cy = cell_of_mm(p.y_mm);
  // Scroll only when the robot leaves a small box around the centre, one cell at a time per
  // tick at most in the normal case (the robot moves less than a cell per grid tick).
  const int16_t mid_x = static_cast<int16_t>(g_view.origin_x() + kGridW / 2);
  const int16_t mid_y = static_cast<int16_t>(g_view.origin_y() + kGridH / 2);
  int16_t nx = g_view.origin_x();
  int16_t ny = g_view.origin_y();
  if (cx > mid_x + kFollowSlackCells)
    nx = static_cast<int16_t>(nx + (cx - mid_x - kFollowSlackCells));
  if (cx < mid_x - kFollowSlackCells)
    nx = static_cast<int16_t>(nx - (mid_x - kFollowSlackCells - cx));
  if (cy > mid_y + kFollowSlackCells)
    ny = static_cast<int16_t>(ny + (cy - mid_y - kFollowSlackCells));
  if (cy < mid_y - kFollowSlackCells)
    ny = static_cast<int16_t>(ny - (mid_y - kFollowSlackCells - cy));
  // Backpressure: every evicted column or row needs a free slot in the strip queue (it is the only
  // copy of those cells until the bridge acknowledges it), so a scroll waits while the link is
  // behind. Only when the robot comes within kForceScrollMarginCells of the window's edge does it
  // scroll anyway, dropping the oldest strips (reported), so that the map around the robot stays
  // live even when the link is dead.
  const int16_t evict_x = static_cast<int16_t>(nx > g_view.origin_x() ? nx - g_view.origin_x()
                                                                      : g_view.origin_x() - nx);
  const int16_t evict_y = static_cast<int16_t>(ny > g_view.origin_y() ? ny - g_view.origin_y()
                                                                      : g_view.origin_y() - ny);
  const int16_t free_slots = static_cast<int16_t>(kStripQueueLen - strips().size());
  if ((evict_x != 0 || evict_y != 0) && evict_x + evict_y > free_slots) {
    const int16_t ex = static_cast<int16_t>(cx - g_view.origin_x());
    const int16_t ey = static_cast<int16_t>(cy - g_view.origin_y());
    const bool near_edge = ex < kForceScrollMarginCells || ey < kForceScrollMarginCells ||
                           ex >= static_cast<int16_t>(kGridW) - kForceScrollMarginCells ||
                           ey >= static_cast<int16_t>(kGridH) - kForceScrollMarginCells;
    if (!near_edge) {
      bump(a.status.scrolls_deferred);
      nx = g_view.origin_x();
      ny = g_view.origin_y();
    }
  }
  if (nx != g_view.origin_x() || ny != g_view.origin_y()) {
#if HM_CFG_APP_DELTAS
    const int16_t ox = g_view.origin_x();
    const int16_t oy = g_view.origin_y();
    g_view.scroll_to(nx, ny, strip_sink, nullptr);
    a.deltas.on_scroll(g_view, ox, oy);
#else
    g_view.scroll_to(nx, ny, strip_sink, nullptr);
#endif
  }
  g_view.tick();

#if HM_CFG_APP_VFH
  // VFH toward the waypoint when there is one, else straight on.
  bam16_t target = p.heading_bam;
  if (a.wp_index < a.wp_count) {
    target =
        atan2_bam(a.waypoints[a.wp_index].y_mm - p.y_mm, a.waypoints[a.wp_index].x_mm - p.x_mm);
  }
  VfhResult res;
  const Status s = a.vfh.evaluate(g_view, cx, cy, target, p.heading_bam, kDefaultVfhParams, res);
  a.status.vfh_valid = s == Status::Ok;
  if (s == Status::Ok) a.status.vfh_heading_bam = res.steer_bam;
#endif
#endif
#if !HM_CFG_APP_VFH
  a.status.vfh_valid = false;  // no VFH: the behaviours steer on raw ranges only
#endif
}

void map_tx() {
  send_mounts_if_due();
#if HM_CFG_APP_GRID
  App& a = g_app;
  // Strips first (they are the only copy of evicted cells), one per tick.
  const QueuedStrip* q = strips().due(a.now_ms, kStripResendMs);
  if (q != nullptr && link_has_room()) {
    // Written from the queue slot itself: a proto::GridStrip (224 cells) would be 120 B of stack.
    if (link_send_payload(
            proto::MsgType::GridStrip,
            [](proto::Writer& w, const void* strip) {
              const QueuedStrip& s = *static_cast<const QueuedStrip*>(strip);
              proto::write_grid_strip(w, s.seq, s.x0_cells, s.y0_cells, s.axis, s.len, s.packed);
            },
            q)) {
      strips().mark_sent(q, a.now_ms);
      bump(a.status.strips_sent);
    }
  }
#endif
  flush_events();
#if HM_CFG_APP_DELTAS
  // Then changed blocks while the UART has room (at most two frames per tick).
  for (uint8_t n = 0; n < 2 && link_has_room(); ++n) {
    DeltaBlock d;
    if (!a.deltas.next_delta(g_view, kDeltaScanBlocks, &d)) break;
    const bool sent = link_send_payload(
        proto::MsgType::GridDelta,
        [](proto::Writer& w, const void* block) {
          const DeltaBlock& b = *static_cast<const DeltaBlock*>(block);
          proto::write_grid_delta(w, b.origin_x_cells, b.origin_y_cells, b.count, b.cells);
        },
        &d);
    if (sent) bump(a.status.deltas_sent);
  }
#endif
}

bool app_window(int16_t* origin_x_cells, int16_t* origin_y_cells, uint8_t* w_cells,
                uint8_t* h_cells) {
#if HM_CFG_APP_GRID
  *origin_x_cells = g_view.origin_x();
  *origin_y_cells = g_view.origin_y();
  *w_cells = g_view.width();
  *h_cells = g_view.height();
  return true;
#else
  (void)origin_x_cells;
  (void)origin_y_cells;
  (void)w_cells;
  (void)h_cells;
  return false;
#endif
}

uint8_t app_window_code(int16_t x_cells, int16_t y_cells) {
#if HM_CFG_APP_GRID
  return g_view.contains(x_cells, y_cells) ? g_view.code_at(x_cells, y_cells) : 0;
#else
  (void)x_cells;
  (void)y_cells;
  return 0;
#endif
}

uint8_t app_strips_queued() {
#if HM_CFG_APP_GRID
  return strips().size();
#else
  return 0;
#endif
}

}  // namespace app
}  // namespace hm

// Rationale
// - Range slots vs. grid: the behaviours react to the latest raw range per direction (fast, no
//   grid lookup), the grid integrates evidence for mapping and VFH. A slot ages out after
//   kRangeMaxAgeMs so a sonar that stops answering cannot hold the robot in collision reaction.
// - A SonarScan carries one pose; readings are batched for at most kScanMaxAgeMs (60 ms, under
//   20 mm of travel at 300 mm/s) so that pose is a fair stand-in for each reading's own.
// - Deltas check a quarter of the blocks per call (kDeltaScanBlocks): on the ATmega2560 64 blocks
//   of 18 bytes, a few hundred microseconds at 16 MHz; a change is reported within 4 map ticks.
