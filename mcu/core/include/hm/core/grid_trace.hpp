/// @file
/// Golden-trace replay: feeds a recorded sequence of poses and sonar readings through the
/// mapping core (scrolling, rays, decay, VFH) and reduces everything it produced to one 32-bit
/// hash. The same bytes give the same hash on x86-64, AVR and Cortex-M; tests/golden holds a
/// trace and its hash (tools/regen-golden.sh regenerates both).
///
/// Trace format (little-endian):
///   header  'H' 'M' 'G' '1' w:u8 h:u8                      window size the replay expects
///   'P'     x_mm:i32 y_mm:i32 heading_bam:u16              robot pose; the window recentres
///   'S'     sonar:u8 range_mm:u16 status:u8                reading of ring sonar 0..7
///   'D'                                                    one decay step
///   'V'     target_bam:u16                                 one VFH evaluation
/// Ring sonar i sits 100 mm from the robot centre at i * 45 degrees, looking outward; the
/// sensor model is kDefaultSonarModel, VFH uses kDefaultVfhParams.
/// Hash: FNV-1a over every evicted strip (x0, y0 as u16 LE, axis, len, packed bytes), every
/// VFH result (status, steer u16, speed u16, sector) and every sonar_update status, finally
/// folded with GridView::hash() of the final window.
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "hm/core/grid.hpp"
#include "hm/core/sonar_ray.hpp"
#include "hm/core/status.hpp"
#include "hm/core/vfh.hpp"

namespace hm {

/// Ring mount of trace sonar @p i (0..7).
SonarMount trace_ring_mount(uint8_t i);

/// Streaming replay (feed the trace in chunks of any size, e.g. from flash on the AVR).
class TraceReplay {
 public:
  /// Replays into @p grid (its size must match the trace header; it is cleared first).
  explicit TraceReplay(GridView& grid);
  /// Consumes @p n bytes. Returns Ok, BadType on an unknown record or BadLength/Mismatch on a
  /// bad header (the replay stops; later feeds return the same status).
  Status feed(const uint8_t* bytes, size_t n);
  /// Hash of everything so far folded with the window's hash. Returns 0 after an error or
  /// when a record is incomplete.
  uint32_t finish() const;
  const SonarStats& stats() const { return stats_; }  ///< sonar counters
  uint16_t strips() const { return strips_; }         ///< strips evicted

 private:
  static Status on_strip(void* ctx, const EvictedStrip& s);
  void mix(uint8_t b) { hash_ = (hash_ ^ b) * 16777619u; }
  void mix16(uint16_t v) {
    mix(static_cast<uint8_t>(v & 0xFFu));
    mix(static_cast<uint8_t>(v >> 8));
  }
  Status record();
  GridView& grid_;
  Vfh vfh_;
  SonarStats stats_;
  PoseMm pose_;
  PoseFrame frame_;
  SonarMount mounts_[8];
  uint32_t hash_;
  uint16_t strips_;
  uint8_t buf_[11];
  uint8_t have_;
  bool header_done_;
  Status status_;
};

/// Replays a whole trace held in RAM into @p grid and returns TraceReplay::finish() (0 on a
/// malformed trace).
uint32_t replay_trace(GridView& grid, const uint8_t* trace, size_t len);

}  // namespace hm
