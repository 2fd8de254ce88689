/// @file
/// Landmark correction from a ground reflectance sensor: tape lines at known coordinates
/// (x = const or y = const) are detected with a threshold + hysteresis + debounce, and crossing
/// one yields a correction of that coordinate of the pose.
///
/// The crossing point is taken as the midpoint of the sensor's estimated positions at the first
/// sample of the tape's leading edge and the first sample of its trailing edge (the positions are
/// remembered when the level first changes, before the debounce confirms it, so debouncing adds no
/// lag). The landmark is identified by nearest distance from that point; it is accepted only when
/// it lies within the gate and no other landmark does (two candidates = ambiguous, rejected).
#pragma once
#include <stdint.h>

#include "hm/core/fixed.hpp"

namespace hm {

/// Which coordinate a tape line fixes.
enum class LandmarkAxis : uint8_t {
  X = 0,  ///< the line x = coord_mm (runs along y); crossing it corrects x
  Y = 1,  ///< the line y = coord_mm (runs along x); crossing it corrects y
};

/// One tape line segment in the world frame.
struct Landmark {
  LandmarkAxis axis;
  int32_t coord_mm;  ///< x (axis X) or y (axis Y) of the line
  int32_t from_mm;   ///< extent along the line (y for axis X, x for axis Y), from_mm <= to_mm
  int32_t to_mm;
};

/// Sensor and gating parameters.
struct LandmarkConfig {
  uint16_t on_adc;       ///< tape starts when the reading reaches this level
  uint16_t off_adc;      ///< tape ends when the reading passes back beyond this level
  bool tape_reads_high;  ///< true: tape reads >= on_adc (> off_adc); false: <= on_adc (< off_adc)
  uint8_t debounce_samples;  ///< consecutive samples needed to accept a level change (>= 1)
  uint16_t gate_mm;          ///< accept landmarks whose line lies within this distance
  uint16_t max_span_mm;      ///< reject a crossing when the sensor moved more than this on the tape
  int16_t sensor_fwd_mm;     ///< sensor position ahead of the pose origin (robot frame)
  int16_t sensor_left_mm;    ///< sensor position to the left of the pose origin
};

/// Outcome of LandmarkDetector::update().
enum class LandmarkEvent : uint8_t {
  None = 0,    ///< no crossing completed this sample
  Corrected,   ///< crossing matched one landmark; the correction is valid
  NoneInGate,  ///< crossing, but no landmark within the gate
  Ambiguous,   ///< crossing, but two or more landmarks within the gate
  AlongLine,   ///< the sensor stayed on the tape longer than max_span_mm (driving along it)
};

/// Correction produced by a matched crossing: add delta_mm to the pose's x (axis X) or y (axis Y).
struct LandmarkCorrection {
  LandmarkAxis axis;
  uint8_t landmark_index;  ///< index into the table
  int32_t delta_mm;        ///< line coordinate minus estimated crossing coordinate
};

/// Crossing detector and matcher over a caller-owned landmark table (size-free view).
class LandmarkDetector {
 public:
  /// @p table / @p count: the landmarks (the table must outlive the detector; count 0 allowed).
  /// Invalid configuration (debounce 0, hysteresis in the wrong direction) is a programming error
  /// (HM_ASSERT 0x0A30).
  LandmarkDetector(const LandmarkConfig& cfg, const Landmark* table, uint8_t count);

  /// Feeds one ground-sensor sample @p adc taken at the pose (@p x_mm, @p y_mm, @p heading_bam)
  /// of the robot origin. Returns the event; on Corrected fills *@p out (never null).
  LandmarkEvent update(uint16_t adc, int32_t x_mm, int32_t y_mm, bam16_t heading_bam,
                       LandmarkCorrection* out);

  /// True while the sensor is (debounced) on tape.
  bool on_tape() const { return on_tape_; }
  /// Counters since construction (saturating at 255).
  uint8_t accepted() const { return accepted_; }
  uint8_t rejected() const { return rejected_; }

  /// Estimated world position of the sensor for a robot pose (exposed for tests and the app).
  void sensor_position(int32_t x_mm, int32_t y_mm, bam16_t heading_bam, int32_t* sx_mm,
                       int32_t* sy_mm) const;

 private:
  LandmarkEvent finish_crossing(int32_t exit_x_mm, int32_t exit_y_mm, LandmarkCorrection* out);

  LandmarkConfig cfg_;
  const Landmark* table_;
  uint8_t count_;
  bool on_tape_ = false;
  uint8_t streak_ = 0;     ///< consecutive samples disagreeing with on_tape_
  int32_t cand_x_mm_ = 0;  ///< sensor position at the first sample of the pending change
  int32_t cand_y_mm_ = 0;
  int32_t entry_x_mm_ = 0;  ///< sensor position at the confirmed leading edge
  int32_t entry_y_mm_ = 0;
  uint8_t accepted_ = 0;
  uint8_t rejected_ = 0;
};

}  // namespace hm
