/// @file
/// Correlative search, refinement and the score-surface covariance (scan_matcher.hpp; rationale
/// at the end).
#include "hm/bridge/slam/scan_matcher.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hm::slam {
namespace {

/// Calls fn(x, y) for the arc of a (anchor frame), sampled at most step_m apart.
template <typename Fn>
void for_each_arc_point(const ArcReading& a, const Pose2& pose, double step_m, Fn&& fn) {
  const double span = 2.0 * a.half_angle_rad;
  const int32_t n = std::max(1, static_cast<int32_t>(std::ceil(span * a.range_m / step_m))) + 1;
  const Pose2 s = geo::compose(pose, a.sensor);
  for (int32_t k = 0; k < n; ++k) {
    const double phi = s.theta_rad - a.half_angle_rad + span * k / (n - 1);
    fn(s.x_m + a.range_m * std::cos(phi), s.y_m + a.range_m * std::sin(phi));
  }
}

}  // namespace

const char* match_status_name(MatchStatus s) {
  switch (s) {
    case MatchStatus::Ok:
      return "ok";
    case MatchStatus::TooFewReadings:
      return "too_few_readings";
    case MatchStatus::EmptyMap:
      return "empty_map";
    case MatchStatus::LowInliers:
      return "low_inliers";
    case MatchStatus::NoGain:
      return "no_gain";
    case MatchStatus::AtEdge:
      return "at_edge";
    case MatchStatus::Degenerate:
      return "degenerate";
  }
  return "?";
}

std::vector<ArcReading> arc_readings(const PseudoScan& scan, const MatchConfig& cfg) {
  std::vector<ArcReading> out;
  for (const StoredReading& r : scan.readings) {
    if (r.range_mm == 0) continue;
    const double range_m = r.range_mm / 1000.0;
    if (range_m < cfg.min_range_m || range_m > cfg.max_range_m) continue;
    ArcReading a;
    a.sensor = sensor_pose(r);
    a.range_m = range_m;
    a.half_angle_rad = r.half_angle_e4_rad * 1e-4;
    a.sigma_m = std::hypot(cfg.sigma_min_m, cfg.sigma_range_frac * range_m);
    out.push_back(a);
  }
  return out;
}

void match_bounds(const std::vector<ArcReading>& arcs, const Pose2& prior, const MatchConfig& cfg,
                  double& min_x, double& min_y, double& max_x, double& max_y) {
  double r_max = 0.0;
  for (const ArcReading& a : arcs)
    r_max = std::max(r_max, std::hypot(a.sensor.x_m, a.sensor.y_m) + a.range_m);
  const double pad = r_max + std::max(cfg.search_xy_m, 0.05) + 0.15;
  min_x = prior.x_m - pad;
  max_x = prior.x_m + pad;
  min_y = prior.y_m - pad;
  max_y = prior.y_m + pad;
}

double ScanMatcher::reading_loglik(const ArcReading& a, double d_m) const {
  const double z = d_m / a.sigma_m;
  const double eps = cfg_.outlier_prob;
  return std::log(eps + (1.0 - eps) * std::exp(-0.5 * z * z)) / cfg_.temperature;
}

void ScanMatcher::prepare(const std::vector<ArcReading>& arcs, double field_res_m) {
  points_.clear();
  first_point_.clear();
  for (const ArcReading& a : arcs) {
    first_point_.push_back(points_.size());
    for_each_arc_point(a, Pose2{}, field_res_m, [&](double x, double y) {
      points_.push_back(ArcPoint{x, y});
    });
  }
  first_point_.push_back(points_.size());
}

double ScanMatcher::score(const DistanceField& field, const std::vector<ArcReading>& arcs,
                          const Pose2& pose, size_t* inliers) const {
  double total = 0.0;
  size_t in = 0;
  for (const ArcReading& a : arcs) {
    double best = std::numeric_limits<double>::infinity();
    for_each_arc_point(a, pose, field.resolution_m(),
                       [&](double x, double y) { best = std::min(best, field.distance_m(x, y)); });
    total += reading_loglik(a, best);
    if (best <= 2.0 * a.sigma_m) ++in;
  }
  if (inliers != nullptr) *inliers = in;
  return total;
}

Pose2 ScanMatcher::refine(const DistanceField& field, const std::vector<ArcReading>& arcs,
                          const Pose2& start) const {
  Pose2 p = start;
  const double res = field.resolution_m();
  for (int iter = 0; iter < 8; ++iter) {
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (const ArcReading& a : arcs) {
      double best = std::numeric_limits<double>::infinity(), bx = 0.0, by = 0.0;
      for_each_arc_point(a, p, res, [&](double x, double y) {
        const double d = field.distance_m(x, y);
        if (d < best) {
          best = d;
          bx = x;
          by = y;
        }
      });
      if (best > 2.5 * a.sigma_m) continue;  // outlier: no pull
      double gx = 0.0, gy = 0.0;
      const double d = field.distance_m(bx, by, &gx, &gy);
      const Eigen::Vector3d j(gx / a.sigma_m, gy / a.sigma_m,
                              (-gx * (by - p.y_m) + gy * (bx - p.x_m)) / a.sigma_m);
      h += j * j.transpose();
      b += j * (d / a.sigma_m);
    }
    if (h.trace() <= 0.0) break;
    const Eigen::Matrix3d damped =
        h + Eigen::Matrix3d(h.diagonal().asDiagonal()) * 0.1 + Eigen::Matrix3d::Identity() * 1e-6;
    Eigen::Vector3d step = -damped.inverse() * b;
    const double move = std::hypot(step(0), step(1));
    if (move > 2.0 * res) step *= 2.0 * res / move;
    step(2) = std::clamp(step(2), -0.02, 0.02);
    p.x_m += step(0);
    p.y_m += step(1);
    p.theta_rad = geo::wrap_rad(p.theta_rad + step(2));
    if (std::hypot(step(0), step(1)) < 1e-4 && std::fabs(step(2)) < 1e-4) break;
  }
  return p;
}

MatchResult ScanMatcher::match(const DistanceField& field, const std::vector<ArcReading>& arcs,
                               const Pose2& prior, double search_xy_m, double search_theta_rad) {
  MatchResult out;
  out.pose = prior;
  out.readings = arcs.size();
  if (arcs.size() < cfg_.min_readings) return out;
  const double res = field.resolution_m();
  prepare(arcs, res);
  double r_max = res;
  for (const ArcPoint& q : points_) r_max = std::max(r_max, std::hypot(q.x_m, q.y_m));
  const double dth = std::clamp(res / r_max, 0.25 * geo::kDegToRad, 1.0 * geo::kDegToRad);
  const int32_t ht = std::max(1, static_cast<int32_t>(std::ceil(search_theta_rad / dth)));
  const int32_t hx = std::max(1, static_cast<int32_t>(std::ceil(search_xy_m / res)));
  const int32_t nt = 2 * ht + 1;
  const int32_t nx = 2 * hx + 1;
  const size_t plane = size_t(nx) * size_t(nx);
  const int32_t w = field.width();
  const int32_t maxc = field.max_cells();
  // Per-reading score by distance (field cells), tempered.
  const size_t tlen = size_t(maxc) + 2;
  tables_.assign(arcs.size() * tlen, 0.0f);
  for (size_t j = 0; j < arcs.size(); ++j) {
    for (size_t d = 0; d < tlen; ++d)
      tables_[j * tlen + d] = static_cast<float>(reading_loglik(arcs[j], double(d) * res));
  }
  grid_.assign(size_t(nt) * plane, 0.0f);
  min_d_.resize(plane);
  base_.resize(points_.size());
  const uint8_t* dist = field.data();
  for (int32_t it = 0; it < nt; ++it) {
    const double th = prior.theta_rad + (it - ht) * dth;
    const double c = std::cos(th), s = std::sin(th);
    for (size_t k = 0; k < points_.size(); ++k) {
      const double wx = prior.x_m + c * points_[k].x_m - s * points_[k].y_m;
      const double wy = prior.y_m + s * points_[k].x_m + c * points_[k].y_m;
      const int32_t ix = std::clamp(
          static_cast<int32_t>(std::floor((wx - field.origin_x_m()) / res)), hx, w - 1 - hx);
      const int32_t iy =
          std::clamp(static_cast<int32_t>(std::floor((wy - field.origin_y_m()) / res)), hx,
                     field.height() - 1 - hx);
      base_[k] =
          int64_t(iy - hx) * w + (ix - hx);  // the (-hx, -hx) corner of the translation window
    }
    float* g = &grid_[size_t(it) * plane];
    for (size_t j = 0; j < arcs.size(); ++j) {
      std::fill(min_d_.begin(), min_d_.end(), DistanceField::kFar);
      for (size_t k = first_point_[j]; k < first_point_[j + 1]; ++k) {
        const uint8_t* p0 = dist + base_[k];
        for (int32_t ty = 0; ty < nx; ++ty) {
          const uint8_t* row = p0 + int64_t(ty) * w;
          uint8_t* m = &min_d_[size_t(ty) * size_t(nx)];
          for (int32_t tx = 0; tx < nx; ++tx) m[tx] = std::min(m[tx], row[tx]);
        }
      }
      const float* table = &tables_[j * tlen];
      for (size_t t = 0; t < plane; ++t) g[t] += table[std::min<size_t>(min_d_[t], tlen - 1)];
    }
  }
  // Best candidate and the score surface's moments (offsets from the prior).
  const size_t best = size_t(std::max_element(grid_.begin(), grid_.end()) - grid_.begin());
  const double top = grid_[best];
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  double mass = 0.0;
  for (size_t i = 0; i < grid_.size(); ++i) {
    const double wgt = std::exp(double(grid_[i]) - top);
    if (wgt < 1e-9) continue;
    const Eigen::Vector3d o(double(int32_t(i % size_t(nx)) - hx) * res,
                            double(int32_t((i / size_t(nx)) % size_t(nx)) - hx) * res,
                            double(int32_t(i / plane) - ht) * dth);
    mass += wgt;
    mean += wgt * o;
    second += wgt * o * o.transpose();
  }
  mean /= mass;
  Eigen::Matrix3d cov = second / mass - mean * mean.transpose();
  cov(0, 0) += res * res / 12.0;
  cov(1, 1) += res * res / 12.0;
  cov(2, 2) += dth * dth / 12.0;
  const int32_t bt = int32_t(best / plane), by = int32_t((best / size_t(nx)) % size_t(nx)),
                bx = int32_t(best % size_t(nx));
  const Pose2 grid_pose{prior.x_m + (bx - hx) * res, prior.y_m + (by - hx) * res,
                        geo::wrap_rad(prior.theta_rad + (bt - ht) * dth)};
  const Pose2 refined = refine(field, arcs, grid_pose);
  const double s_grid = score(field, arcs, grid_pose);
  const double s_ref = score(field, arcs, refined);
  out.pose = s_ref >= s_grid ? refined : grid_pose;
  size_t inliers = 0;
  const double s_final = score(field, arcs, out.pose, &inliers);
  out.gain = s_final - score(field, arcs, prior);
  out.inlier_fraction = double(inliers) / double(arcs.size());
  // Covariance: floors, conservative scale; degeneracy from the translation block's eigenvalues.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov.topLeftCorner<2, 2>());
  Eigen::Vector2d lam = eig.eigenvalues().cwiseMax(cfg_.sigma_floor_xy_m * cfg_.sigma_floor_xy_m);
  out.sigma_major_m = std::sqrt(lam(1));
  out.sigma_theta_rad = std::sqrt(std::max(cov(2, 2), 0.0));
  const double uniform_xy = search_xy_m / std::sqrt(3.0);
  const double uniform_th = search_theta_rad / std::sqrt(3.0);
  const bool major_free = out.sigma_major_m > cfg_.degenerate_frac * uniform_xy;
  const bool minor_free = std::sqrt(lam(0)) > cfg_.degenerate_frac * uniform_xy;
  // A heading flat over the window, or best on its edge, is unobserved (see the end of the
  // file); the pose keeps the prior's heading then.
  const bool theta_free =
      bt == 0 || bt == nt - 1 || out.sigma_theta_rad > cfg_.degenerate_frac * uniform_th;
  if (theta_free) out.pose.theta_rad = prior.theta_rad;
  lam *= cfg_.cov_scale;
  if (major_free) lam(1) = cfg_.unobserved_var_m2;
  const Eigen::Matrix2d v = eig.eigenvectors();
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  c.topLeftCorner<2, 2>() = v * lam.asDiagonal() * v.transpose();
  const double var_th =
      std::max(cov(2, 2), cfg_.sigma_floor_theta_rad * cfg_.sigma_floor_theta_rad) * cfg_.cov_scale;
  c(2, 2) = theta_free ? cfg_.unobserved_var_rad2 : var_th;
  if (!major_free && !theta_free) {
    // Keep the position-heading correlation of a well-conditioned match (scaled alike).
    c(0, 2) = c(2, 0) = cov(0, 2) * cfg_.cov_scale;
    c(1, 2) = c(2, 1) = cov(1, 2) * cfg_.cov_scale;
    if (!(c.determinant() > 0.0)) c(0, 2) = c(2, 0) = c(1, 2) = c(2, 1) = 0.0;
  }
  out.cov = c;
  out.partial = major_free || theta_free;
  const bool edge = bx == 0 || bx == nx - 1 || by == 0 || by == nx - 1;
  if (edge) {
    out.status = MatchStatus::AtEdge;
  } else if (out.inlier_fraction < cfg_.min_inlier_fraction) {
    out.status = MatchStatus::LowInliers;
  } else if (out.gain < cfg_.min_gain) {
    out.status = MatchStatus::NoGain;
  } else if (minor_free || (theta_free && !cfg_.accept_unobserved_heading)) {
    out.status = MatchStatus::Degenerate;
  } else {
    out.status = MatchStatus::Ok;
  }
  if (out.status == MatchStatus::Ok) {
    for (const ArcReading& a : arcs) {
      double bestd = std::numeric_limits<double>::infinity(), qx = 0.0, qy = 0.0;
      for_each_arc_point(a, out.pose, res, [&](double x, double y) {
        const double d = field.distance_m(x, y);
        if (d < bestd) {
          bestd = d;
          qx = x;
          qy = y;
        }
      });
      const int64_t i = field.index_of(qx, qy);
      if (bestd <= 2.0 * a.sigma_m && i >= 0 && field.cells_at(i) != DistanceField::kFar) {
        out.matched_cells.push_back(field.nearest_cell(i));
      }
    }
  }
  return out;
}

}  // namespace hm::slam

// Rationale
// - Arc scoring: the HC-SR04 reports the first echo from anywhere across its 30 degree cone, so
//   the surface that answered lies on the arc at the measured range, not on the axis. The arc's
//   smallest distance to the map is the reading's residual; it is small both when the cone faces
//   a wall (the arc touches it at the foot of the normal) and when the wall is met by the cone's
//   edge (the arc crosses it there). Placing the point on the axis instead puts it up to 18 % of
//   the range in front of a wall seen obliquely.
// - Reading likelihood: a Gaussian in that distance with the range noise (3 % of range, floored),
//   mixed with an outlier probability (crosstalk, furniture not yet mapped); its log is summed
//   over readings and divided by a temperature, because the readings of one pseudo-scan share
//   their errors (one wall seen by many pings, the pseudo-scan's own odometry).
// - Search: every rotation step moves the farthest arc point by at most one field cell, every
//   translation step is one field cell, so a rotation's points are looked up once as field indices
//   and every translation is the same indices plus one offset: the inner loop is a byte-wise
//   minimum over a contiguous row (vectorised by the compiler).
// - Covariance (Olson 2009, section IV): the candidates' scores read as probabilities give the
//   mean and second moment of the pose; quantisation adds step^2 / 12 per axis. The result is
//   inflated (cov_scale) and floored: it enters a filter that already trusts its odometry.
// - Degeneracy: a direction along which the score surface is nearly flat has a standard deviation
//   close to a uniform spread over the window (half-width / sqrt(3)). In a corridor that is its
//   axis: the variance along it is replaced by a huge one, so the filter corrects only across
//   the corridor and the heading. Both translation directions flat: refused.
// - Heading: an arc turned about its own sensor by less than its half-angle still touches the
//   same wall, so a pseudo-scan's heading rests only on its lever arms (the ring radius and the
//   stretch driven). Its score surface is often flat over the window. Such a match is refused by
//   default: applied as translation only (variance unobserved_var_rad2 on the heading,
//   accept_unobserved_heading), its translation, taken at the prior's heading, is biased by the
//   heading error, and the filter's position-heading correlation turns that bias into a heading
//   error (tests/slam/map_correction_test.cpp: end 0.53 m accepted, 0.30 m refused, 0.45 m
//   without slam).
// - Gain: the match must beat the prior pose by min_gain (tempered log-likelihood; twice it is a
//   likelihood-ratio statistic), so a robot whose odometry is already right is not moved by the
//   map's own quantisation; a best candidate on the window's edge means the optimum may lie
//   outside it, and is refused too.
