// Landmark correction from a ground reflectance sensor (see landmark.hpp).
// HM_ASSERT ids of this module: 0x0A30 invalid LandmarkConfig or table.
#include "hm/core/landmark.hpp"

#include "hm/core/assert.hpp"
#include "hm/core/util.hpp"

namespace hm {

LandmarkDetector::LandmarkDetector(const LandmarkConfig& cfg, const Landmark* table, uint8_t count)
    : cfg_(cfg), table_(table), count_(count) {
  HM_ASSERT(0x0A30, cfg.debounce_samples >= 1 && (table != nullptr || count == 0));
  HM_ASSERT(0x0A30, cfg.tape_reads_high ? cfg.off_adc < cfg.on_adc : cfg.off_adc > cfg.on_adc);
}

void LandmarkDetector::sensor_position(int32_t x_mm, int32_t y_mm, bam16_t heading_bam,
                                       int32_t* sx_mm, int32_t* sy_mm) const {
  const int16_t c = cos_q15(heading_bam);
  const int16_t s = sin_q15(heading_bam);
  *sx_mm = x_mm + mul_q15(cfg_.sensor_fwd_mm, c) - mul_q15(cfg_.sensor_left_mm, s);
  *sy_mm = y_mm + mul_q15(cfg_.sensor_fwd_mm, s) + mul_q15(cfg_.sensor_left_mm, c);
}

LandmarkEvent LandmarkDetector::update(uint16_t adc, int32_t x_mm, int32_t y_mm,
                                       bam16_t heading_bam, LandmarkCorrection* out) {
  bool disagrees;
  if (on_tape_) {
    disagrees = cfg_.tape_reads_high ? adc < cfg_.off_adc : adc > cfg_.off_adc;
  } else {
    disagrees = cfg_.tape_reads_high ? adc >= cfg_.on_adc : adc <= cfg_.on_adc;
  }
  if (!disagrees) {
    streak_ = 0;
    return LandmarkEvent::None;
  }
  if (streak_ == 0) sensor_position(x_mm, y_mm, heading_bam, &cand_x_mm_, &cand_y_mm_);
  streak_ = sat_inc_u8(streak_);
  if (streak_ < cfg_.debounce_samples) return LandmarkEvent::None;
  streak_ = 0;
  on_tape_ = !on_tape_;
  if (on_tape_) {
    entry_x_mm_ = cand_x_mm_;
    entry_y_mm_ = cand_y_mm_;
    return LandmarkEvent::None;
  }
  const LandmarkEvent ev = finish_crossing(cand_x_mm_, cand_y_mm_, out);
  if (ev == LandmarkEvent::Corrected) {
    accepted_ = sat_inc_u8(accepted_);
  } else {
    rejected_ = sat_inc_u8(rejected_);
  }
  return ev;
}

LandmarkEvent LandmarkDetector::finish_crossing(int32_t exit_x_mm, int32_t exit_y_mm,
                                                LandmarkCorrection* out) {
  const int32_t dx_mm = clamp<int32_t>(exit_x_mm - entry_x_mm_, -30000, 30000);
  const int32_t dy_mm = clamp<int32_t>(exit_y_mm - entry_y_mm_, -30000, 30000);
  const uint16_t span_mm =
      isqrt_u32(static_cast<uint32_t>(dx_mm * dx_mm) + static_cast<uint32_t>(dy_mm * dy_mm));
  if (span_mm > cfg_.max_span_mm) return LandmarkEvent::AlongLine;
  const int32_t mid_x_mm = entry_x_mm_ + round_shift_i32(exit_x_mm - entry_x_mm_, 1);
  const int32_t mid_y_mm = entry_y_mm_ + round_shift_i32(exit_y_mm - entry_y_mm_, 1);
  uint8_t in_gate = 0;
  uint8_t best = 0;
  int32_t best_dist_mm = 0;
  for (uint8_t i = 0; i < count_; ++i) {
    const Landmark& lm = table_[i];
    const bool is_x = lm.axis == LandmarkAxis::X;
    const int32_t across_mm = is_x ? mid_x_mm : mid_y_mm;
    const int32_t along_mm = is_x ? mid_y_mm : mid_x_mm;
    if (along_mm < lm.from_mm - cfg_.gate_mm || along_mm > lm.to_mm + cfg_.gate_mm) continue;
    const int32_t dist_mm = abs32(lm.coord_mm - across_mm);
    if (dist_mm > cfg_.gate_mm) continue;
    if (in_gate == 0 || dist_mm < best_dist_mm) {
      best = i;
      best_dist_mm = dist_mm;
    }
    ++in_gate;
  }
  if (in_gate == 0) return LandmarkEvent::NoneInGate;
  if (in_gate > 1) return LandmarkEvent::Ambiguous;
  const Landmark& lm = table_[best];
  out->axis = lm.axis;
  out->landmark_index = best;
  out->delta_mm = lm.coord_mm - (lm.axis == LandmarkAxis::X ? mid_x_mm : mid_y_mm);
  return LandmarkEvent::Corrected;
}

}  // namespace hm

// Rationale
// - Midpoint of entry and exit: a tape of width w is entered w/2 before its centre line and left
//   w/2 after it, whatever the direction of travel, so the midpoint of the two edge positions is
//   the centre line's crossing without knowing w or the sensor's optical footprint. Both edges are
//   timestamped at their first sample, so debounce delays cancel too.
// - The midpoint error that remains is the odometry drift accumulated while on the tape, which is
//   small because max_span_mm bounds the distance travelled on it; the same bound rejects runs
//   along a line, where the midpoint says nothing about the line's coordinate.
// - Gating by "exactly one landmark within gate_mm" rather than "nearest" alone: when the pose
//   error approaches half the spacing of two parallel lines, the nearest one can be the wrong one;
//   refusing is cheaper than a wrong correction by a whole line spacing. Choose gate_mm below half
//   the smallest spacing of parallel lines so that, with an estimate error under gate_mm, the
//   true line is always the unique candidate.
// - Differences are clamped to +-30 m so that dx^2 + dy^2 fits in uint32_t.
