/// @file
/// The bridge's global map: a dense grid that grows (re-allocating with an origin shift, in whole
/// chunks) as the robot explores, with two layers per cell:
///   1. the HIMM counts assembled from the firmware's strips and live window deltas (4-bit codes:
///      0 = never observed, k > 0 = HIMM count k - 1), and
///   2. a Bayesian log-odds layer built from raw sonar readings and fused poses (sonar_model.hpp).
/// Occupied / free / unknown come from the log-odds layer: Occupied when the log-odds is at least
/// logit(occupied_prob), Free when at most logit(free_prob), Unknown otherwise (defaults 0.65 and
/// 0.196, the map_server defaults, so the exported YAML states the same thresholds). The counts
/// layer has its own classes (count_class(), thresholds from the HIMM rule, derived at the end of
/// this file), for scoring the firmware's map beside the bridge's.
#pragma once
#include <cstdint>
#include <optional>
#include <vector>

#include "hm/bridge/mapping/cell.hpp"
#include "hm/bridge/mapping/sonar_model.hpp"
#include "hm/proto/messages.hpp"

namespace hm::mapping {

/// Construction parameters of a GlobalMap.
struct MapConfig {
  double resolution_m = 0.05;  ///< cell edge (m), > 0; also the firmware strips' cell size
  int32_t chunk_cells = 64;    ///< growth granularity (cells), > 0
  double logodds_min = -4.0;   ///< clamp of the log-odds layer
  double logodds_max = 4.0;
  double occupied_prob = 0.65;  ///< classification thresholds (probabilities)
  double free_prob = 0.196;
  /// Classes of the HIMM counts layer (count_class()): Occupied from count counts_occupied up,
  /// Free below count counts_free_below, Unknown between (and for never observed cells).
  uint8_t counts_occupied = 3;
  uint8_t counts_free_below = 1;
  SonarModelParams sonar;
};

/// A run of HIMM codes from the firmware (first cell in global map cells, then +1 along axis).
struct CountStrip {
  int32_t x0 = 0;
  int32_t y0 = 0;
  proto::StripAxis axis = proto::StripAxis::Row;  ///< Row: codes run along +x; Column: along +y
  std::vector<uint8_t> codes;                     ///< 4-bit codes 0..15 (0 = never observed)
};

/// Growing two-layer map. Not thread-safe. Class changes are logged for one consumer (the
/// explorer's incremental frontier tracker) and drained with take_class_changes().
class GlobalMap {
 public:
  /// Creates an empty map (no cells allocated). cfg.resolution_m must be > 0.
  explicit GlobalMap(const MapConfig& cfg = MapConfig{});

  /// The configuration the map was built with.
  const MapConfig& config() const { return cfg_; }
  /// Cell edge in metres.
  double resolution_m() const { return cfg_.resolution_m; }
  /// Global cell containing world point (x_m, y_m) (floor division).
  Cell cell_of(double x_m, double y_m) const;
  /// World coordinates of the centre of cell c (m).
  Point2 centre_of(Cell c) const;

  /// Grows the allocation (never shrinks) so that every cell of [lo, hi] is inside; old cells keep
  /// their values. Increments geometry_version() when it re-allocates.
  void ensure_contains(Cell lo, Cell hi);
  /// Allocated extent: global cell of local (0, 0), and size in cells (0 x 0 when empty).
  int32_t origin_x() const { return origin_x_; }
  int32_t origin_y() const { return origin_y_; }
  int32_t width() const { return width_; }
  int32_t height() const { return height_; }
  /// Changes whenever the allocation changes (consumers holding local indices must rebuild).
  uint64_t geometry_version() const { return geometry_version_; }
  /// Sonar readings integrated so far (echoes and no-echoes; refused ones not counted).
  uint64_t sonar_readings() const { return sonar_readings_; }
  /// Smallest rectangle holding every cell observed in either layer; false when none is.
  bool observed_bounds(Cell& lo, Cell& hi) const;

  // ---- HIMM counts layer ----
  /// Sets the 4-bit code of cell c (0..15; larger values are clamped to 15), growing the map.
  void set_count_code(Cell c, uint8_t code);
  /// Code of cell c; 0 (never observed) outside the allocation.
  uint8_t count_code(Cell c) const;
  /// Writes a firmware strip. Code 0 ("never observed by the firmware") leaves the cell as it is,
  /// so an evicted strip never erases what an earlier strip delivered.
  void apply_strip(const CountStrip& strip);
  /// Class of a counts-layer code: Unknown for code 0 and for counts in
  /// [counts_free_below, counts_occupied), Occupied from config().counts_occupied up, Free below
  /// config().counts_free_below.
  CellClass class_of_count_code(uint8_t code) const;
  /// Class of cell c in the counts layer (class_of_count_code(count_code(c))).
  CellClass count_class(Cell c) const { return class_of_count_code(count_code(c)); }
  /// The counts layer's classes, one byte per allocated cell, written to @p storage (resized), and
  /// a view of them like class_view() (valid while @p storage is neither changed nor destroyed).
  ClassGridView counts_class_view(std::vector<uint8_t>& storage) const;

  // ---- log-odds layer ----
  /// Integrates one sonar reading with the sonar model (config().sonar, sonar_model.hpp) against
  /// the current map: free evidence over the inner cone stops at known obstacles and at occupied
  /// evidence on walls met at grazing incidence; the echo's occupied evidence goes to the arc cells
  /// that can explain it. The arc is widened to at least 0.75 cell so the cell holding the echo is
  /// always on it; cells whose centre lies within half a cell of the beam axis count as inside the
  /// cone. Readings below min_range_m, or with a half-angle outside (0, pi/2), are ignored.
  void integrate_sonar(const SonarReading& reading);
  /// Resets the log-odds layer to "never touched" (p = 0.5, Unknown) and keeps the counts layer and
  /// the allocation, so the layer can be re-rendered from stored readings along a corrected
  /// trajectory. The class-change log is marked overflowed (its consumer recomputes from
  /// class_view()).
  void clear_logodds();
  /// Keeps every reading integrate_sonar() takes from now on (off by default), for
  /// rerender_knowing_walls(). Memory: about 56 B per reading.
  void keep_readings(bool on) { keep_readings_ = on; }
  /// Readings kept so far.
  size_t kept_readings() const { return kept_.size(); }
  /// Re-renders the log-odds layer from the kept readings, in their order, with the cells
  /// Occupied now (and their wall directions) known from the first reading on: a reading taken
  /// before a wall was mapped no longer clears what lies behind it (the walls it met at grazing
  /// incidence return no echo and hid nothing from the first pass). The counts layer and the
  /// allocation are kept. Does nothing without kept readings. Rationale: global_map_sonar.cpp.
  void rerender_knowing_walls();
  /// Adds delta to the log-odds of cell c (clamped), growing the map; logs class changes.
  void add_logodds(Cell c, double delta);
  /// Log-odds of cell c; 0 (p = 0.5) outside the allocation.
  double logodds(Cell c) const;
  /// True when a sonar reading or add_logodds has touched cell c.
  bool logodds_seen(Cell c) const;
  /// Class of cell c from the log-odds thresholds; Unknown outside the allocation.
  CellClass cell_class(Cell c) const;
  /// Log-odds thresholds: Occupied when >= occupied_logodds(), Free when <= free_logodds().
  double occupied_logodds() const { return occ_logodds_; }
  double free_logodds() const { return free_logodds_; }
  /// View of the class layer (valid until the next call that grows the map).
  ClassGridView class_view() const;
  /// Cells whose class changed since the last call (may repeat a cell), then clears the log. The
  /// log holds at most one entry per allocated cell (at least 4096); past that it is dropped and
  /// *overflowed (optional) is set, and the consumer must recompute from class_view(). Memory stays
  /// bounded when nobody drains the log.
  std::vector<Cell> take_class_changes(bool* overflowed = nullptr);

 private:
  int64_t local_index(Cell c) const {
    return int64_t(c.y - origin_y_) * width_ + (c.x - origin_x_);
  }
  bool inside(Cell c) const {
    return c.x >= origin_x_ && c.y >= origin_y_ && c.x < origin_x_ + width_ &&
           c.y < origin_y_ + height_;
  }
  void set_logodds_local(int64_t i, Cell c, double value);
  /// Angular bins across a cone for blocking free evidence.
  static constexpr int32_t kSonarBins = 64;
  /// Per-reading geometry of an echo, computed once (global_map_sonar.cpp).
  struct Beam {
    double x_m, y_m;      ///< sensor (m)
    double c, s;          ///< cos, sin of the axis heading
    double range_m;       ///< measured range (m)
    double half_depth_m;  ///< half a cell's extent along the beam (m)
    double sigma_m;       ///< standard deviation of the surface's range (m)
    double ring_m;     ///< half-width of the band around range_m where a cell's role is uncertain
    double tan_beta;   ///< tangent of the cone's half-angle
    double tan_free;   ///< tangent of the free cone's half-angle
    double bin_scale;  ///< angular bins per unit of tangent
  };
  /// One cone cell of the reading being integrated.
  struct ConeCell {
    int64_t index;  ///< local index
    Cell cell;
    float range_m;      ///< centre's distance from the sensor (m)
    float tan_off;      ///< |tan| of the centre's angle from the axis
    int32_t bin;        ///< angular bin of the centre, 0 .. kSonarBins - 1
    float before;       ///< P(the cell lies wholly before the echoing surface), less on_arc
    float on_arc;       ///< how well the cell's near face explains the range, in [0, 1]
    float detect;       ///< arc cells: P(the cell returns this echo | occupied), 0 when hidden
    float q;            ///< arc cells: P(occupied) * detect, then the increment
    uint8_t incidence;  ///< Incidence of the ray from the sensor (cells with occupied evidence)
  };
  /// How a ray meets the occupied evidence around a cell.
  enum class Incidence : uint8_t { NoWall, Facing, Grazing };
  /// Whether the occupied cells around cell c form a wall (a line) and, if so, whether a ray
  /// along world direction (ux, uy) (unit) meets it within the critical incidence (Facing) or
  /// beyond it (Grazing).
  Incidence wall_incidence(Cell c, double ux, double uy, const float* logodds) const;
  /// True when cell i was Occupied before rerender_knowing_walls() started.
  bool prior_wall(int64_t i) const {
    return !prior_logodds_.empty() && double(prior_logodds_[size_t(i)]) >= occ_logodds_;
  }
  /// Grows the map over the sector of half-angle beta_rad and radius extent_m at the reading's
  /// sensor; returns its bounding cells (padded by one) in lo, hi.
  void cover_sector(const SonarReading& reading, double extent_m, Cell& lo, Cell& hi);
  /// Narrows [k0, k1] (column offsets from the box's first column, whose centre is dx0 from the
  /// sensor; the row's centre is dy from it, m) to the columns that can lie inside the cone.
  void clip_row(const Beam& b, double dx0, double dy, double half, int32_t& k0, int32_t& k1) const;
  /// Pass 1 of an echo: the cone's cells into free_cells_ / arc_cells_, blocks into block_m_.
  void collect_cone(const Beam& b, Cell lo, Cell hi);
  /// Pass 2: the arc cells' increments (explaining away), into ConeCell::q.
  void score_arc(const Beam& b);
  /// Pass 3: applies the free and arc increments.
  void apply_cone();
  void integrate_no_echo(const SonarReading& reading, double extent_m);

  MapConfig cfg_;
  double occ_logodds_;
  double free_logodds_;
  double free_stop_logodds_;  ///< logit(cfg_.sonar.free_stop_prob)
  double grazing_cos2_;       ///< -cos(2 * critical incidence)
  int32_t origin_x_ = 0;
  int32_t origin_y_ = 0;
  int32_t width_ = 0;
  int32_t height_ = 0;
  uint64_t geometry_version_ = 0;
  uint64_t sonar_readings_ = 0;
  std::vector<uint8_t> counts_;   ///< 4-bit codes
  std::vector<float> logodds_;    ///< clamped log-odds
  std::vector<uint8_t> classes_;  ///< CellClass derived from logodds_
  std::vector<uint8_t> seen_;     ///< 1 once the log-odds layer touched the cell
  std::vector<Cell> changes_;
  bool changes_overflowed_ = false;
  std::optional<SonarTable> sonar_table_;  ///< for the last half-angle seen
  bool keep_readings_ = false;
  std::vector<SonarReading> kept_;    ///< readings for rerender_knowing_walls()
  std::vector<float> prior_logodds_;  ///< during a re-render: the layer before it
  std::vector<ConeCell> free_cells_;  ///< scratch of integrate_sonar
  std::vector<ConeCell> arc_cells_;
  std::vector<float> block_m_;  ///< per angular bin: range where free evidence stops
};

}  // namespace hm::mapping

// Counts-layer classes. HIMM has no probability to threshold: a count is +3 per echo and -1 per
// beam that passed the cell (firmware counts 0..14, ceiling 10 on the Uno), so the thresholds
// follow from that rule and from how the firmware itself reads a count, as the certainty c of its
// VFH (magnitude c^2 (a - b d)).
// - Free below 1 (count 0): every echo the cell ever had has been cancelled by passes, three per
//   echo; the VFH gives the cell no weight.
// - Occupied from 3: at least one echo's +3 still stands after the passes (a cell seen once by an
//   echo and never passed holds exactly 3); the VFH weighs it at least 9 times a count of 1.
// - Counts 1 and 2 are Unknown: one echo, one or two passes from cancelled; contested evidence, as
//   in the band between the log-odds layer's thresholds.
