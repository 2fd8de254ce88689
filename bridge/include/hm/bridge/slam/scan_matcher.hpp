/// @file
/// Scan matcher: the anchor pose of a pseudo-scan against a DistanceField of the map, by a
/// correlative search over (x, y, theta) (Olson 2009, "Real-time correlative scan matching") and a
/// Gauss-Newton refinement. A sonar echo says "a surface lies at this range somewhere across the
/// cone", so a reading is scored by the arc at its range: the smallest distance from the arc to an
/// occupied cell, against the range noise. The covariance comes from the score surface over the
/// search volume; a match is refused when the pseudo-scan is too sparse, fits the map poorly,
/// does not beat the prior pose significantly, lies on the search volume's edge, or is degenerate
/// (a corridor: loose along its axis; that axis is then left unobserved, or the match refused).
/// A heading the scan does not pin down is refused too, unless accept_unobserved_heading (then
/// left unobserved: the filter keeps its own).
#pragma once
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "hm/bridge/slam/distance_field.hpp"
#include "hm/bridge/slam/pseudo_scan.hpp"

namespace hm::slam {

/// Tuning of the matcher (distances m, angles rad).
struct MatchConfig {
  double search_xy_m = 0.25;       ///< half-width of the translation search
  double search_theta_rad = 0.10;  ///< half-width of the rotation search
  double min_range_m = 0.10;       ///< echoes nearer than this are not used
  double max_range_m = 3.0;        ///< nor beyond this (HC-SR04 unreliable far out)
  double sigma_min_m = 0.03;       ///< range-to-surface standard deviation: floor ...
  double sigma_range_frac = 0.03;  ///< ... and proportional part (HC-SR04: 3 %)
  double outlier_prob = 0.2;       ///< echo explained by nothing on the map (crosstalk, new wall)
  /// The readings of a pseudo-scan are not independent (one wall, one pose error): their summed
  /// log-likelihood is divided by this before it is read as a probability.
  double temperature = 4.0;
  size_t min_readings = 12;          ///< echoes in range needed to try
  size_t min_occupied_cells = 10;    ///< occupied map cells near the scan needed to try
  double min_inlier_fraction = 0.4;  ///< readings within 2 sigma of the map at the match
  double min_gain = 3.0;             ///< tempered log-likelihood gain over the prior pose
  /// A direction is unobserved when its standard deviation exceeds this fraction of a uniform
  /// spread over the search window (half-width / sqrt(3)).
  double degenerate_frac = 0.45;
  double sigma_floor_xy_m = 0.02;  ///< covariance floors
  double sigma_floor_theta_rad = 0.0087;
  double cov_scale = 2.0;             ///< conservative inflation of the score-surface covariance
  double unobserved_var_m2 = 100.0;   ///< variance given to an unobserved direction
  double unobserved_var_rad2 = 10.0;  ///< ... and to an unobserved heading
  /// false: a match whose heading is unobserved is refused (Degenerate) rather than applied as
  /// translation only.
  bool accept_unobserved_heading = false;
};

/// Why a match was refused (Applied when it was not).
enum class MatchStatus : uint8_t {
  Ok = 0,
  TooFewReadings,
  EmptyMap,
  LowInliers,
  NoGain,
  AtEdge,
  Degenerate,
};
constexpr int kMatchStatuses = 7;
/// Short name of a status ("ok", "too_few_readings", ...), for counters and reports.
const char* match_status_name(MatchStatus s);

/// Result of one match.
struct MatchResult {
  MatchStatus status = MatchStatus::TooFewReadings;
  Pose2 pose;                                         ///< matched anchor pose (map frame)
  Eigen::Matrix3d cov = Eigen::Matrix3d::Identity();  ///< over x_m, y_m, theta_rad
  bool partial = false;  ///< one translation direction or the heading unobserved (inflated)
  size_t readings = 0;   ///< echoes used
  double inlier_fraction = 0.0;
  double gain = 0.0;           ///< tempered log-likelihood gain over the prior
  double sigma_major_m = 0.0;  ///< largest translation standard deviation before inflation
  double sigma_theta_rad = 0.0;
  std::vector<mapping::Cell> matched_cells;  ///< nearest occupied cell of each inlier
};

/// One echo prepared for matching: the sensor in the anchor frame and its arc.
struct ArcReading {
  Pose2 sensor;
  double range_m = 0.0;
  double half_angle_rad = 0.0;
  double sigma_m = 0.0;
};

/// The echoes of scan usable by cfg (range limits).
std::vector<ArcReading> arc_readings(const PseudoScan& scan, const MatchConfig& cfg);

/// The world box a match of arcs around prior can touch (for DistanceField::build), m.
void match_bounds(const std::vector<ArcReading>& arcs, const Pose2& prior, const MatchConfig& cfg,
                  double& min_x, double& min_y, double& max_x, double& max_y);

/// Correlative matcher with reusable scratch. Not thread-safe.
class ScanMatcher {
 public:
  explicit ScanMatcher(const MatchConfig& cfg = MatchConfig{}) : cfg_(cfg) {}
  const MatchConfig& config() const { return cfg_; }
  void set_config(const MatchConfig& cfg) { cfg_ = cfg; }

  /// Matches arcs (anchor frame) around prior (map frame) against field, which must cover
  /// match_bounds(). search_xy_m / search_theta_rad (> 0) override the config's half-widths.
  MatchResult match(const DistanceField& field, const std::vector<ArcReading>& arcs,
                    const Pose2& prior, double search_xy_m, double search_theta_rad);

  /// Tempered log-likelihood of arcs at pose (bilinear distances). inliers (optional) receives
  /// the number of readings within 2 sigma of the map.
  double score(const DistanceField& field, const std::vector<ArcReading>& arcs, const Pose2& pose,
               size_t* inliers = nullptr) const;

 private:
  struct ArcPoint {
    double x_m, y_m;  ///< anchor frame
  };
  void prepare(const std::vector<ArcReading>& arcs, double field_res_m);
  Pose2 refine(const DistanceField& field, const std::vector<ArcReading>& arcs,
               const Pose2& start) const;
  double reading_loglik(const ArcReading& a, double d_m) const;

  MatchConfig cfg_;
  std::vector<ArcPoint> points_;     ///< arc samples of every reading
  std::vector<size_t> first_point_;  ///< readings' first sample (+ one past the end)
  std::vector<float> tables_;        ///< per reading: log-likelihood by distance in field cells
  std::vector<float> grid_;          ///< score per (theta, y, x) candidate
  std::vector<uint8_t> min_d_;       ///< scratch: per translation, the reading's distance
  std::vector<int64_t> base_;        ///< scratch: field index of each sample at a rotation
};

}  // namespace hm::slam
