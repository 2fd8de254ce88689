#include "hm/bridge/check/ring_rotation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hm/bridge/geometry/geometry.hpp"

namespace hm::check {

namespace {

struct Vec {
  double x, y;
};

constexpr double kMinYawRad = 8.0 * geo::kDegToRad;
constexpr double kMaxYawRad = 110.0 * geo::kDegToRad;
constexpr double kYawStepRad = 1.0 * geo::kDegToRad;
constexpr double kMisfitCapM = 0.5;  // a mount's misfit counts at most this much
constexpr double kPivotsM[] = {0.0, 0.05, -0.05, 0.1, -0.1};

/// Distance along the ray o + t d (|d| = 1) to its first crossing of segment a-b, or none.
std::optional<double> ray_cut(Vec o, Vec d, Vec a, Vec b) {
  const Vec e{b.x - a.x, b.y - a.y};
  const double den = d.x * e.y - d.y * e.x;
  if (std::fabs(den) < 1e-12) return std::nullopt;
  const Vec w{a.x - o.x, a.y - o.y};
  const double t = (w.x * e.y - w.y * e.x) / den;
  const double u = (w.x * d.y - w.y * d.x) / den;
  if (t <= 0.0 || u < 0.0 || u > 1.0) return std::nullopt;
  return t;
}

/// Echo points of @p p in the robot frame, in mount order (which is bearing order), and whether
/// the mounts go all the way round (the outline closes).
std::vector<Vec> outline(const std::vector<mapping::SonarMount>& mounts, const RangeProfile& p) {
  std::vector<Vec> pts;
  for (size_t i = 0; i < mounts.size() && i < p.size(); ++i) {
    if (!p[i]) continue;
    const mapping::SonarMount& m = mounts[i];
    pts.push_back({m.x_m + *p[i] * std::cos(m.theta_rad), m.y_m + *p[i] * std::sin(m.theta_rad)});
  }
  return pts;
}

bool closed_ring(const std::vector<mapping::SonarMount>& mounts) {
  if (mounts.size() < 3) return false;
  const double step = geo::wrap_rad(mounts[1].theta_rad - mounts[0].theta_rad);
  return std::fabs(step * static_cast<double>(mounts.size())) > 1.9 * geo::kPi;
}

/// Misfit of rotation @p yaw about the pivot (0, @p pivot_y) of the first outline against the
/// second profile; *matched counts the mounts compared.
double misfit(const std::vector<mapping::SonarMount>& mounts, const std::vector<Vec>& pts,
              bool closed, const RangeProfile& after, double yaw, double pivot_y, int* matched) {
  // The old outline in the new robot frame: p' = R(-yaw) (p - c) + c' where the pivot c stays put
  // in the world: c' = c.
  const double cs = std::cos(-yaw), sn = std::sin(-yaw);
  std::vector<Vec> q(pts.size());
  for (size_t k = 0; k < pts.size(); ++k) {
    const double x = pts[k].x, y = pts[k].y - pivot_y;
    q[k] = {cs * x - sn * y, sn * x + cs * y + pivot_y};
  }
  const size_t edges = closed ? q.size() : (q.empty() ? 0 : q.size() - 1);
  double sum = 0.0;
  int n = 0, missing = 0;
  for (size_t i = 0; i < mounts.size() && i < after.size(); ++i) {
    if (!after[i]) continue;
    const mapping::SonarMount& m = mounts[i];
    const Vec o{m.x_m, m.y_m}, d{std::cos(m.theta_rad), std::sin(m.theta_rad)};
    std::optional<double> best;
    for (size_t k = 0; k < edges; ++k) {
      const std::optional<double> t = ray_cut(o, d, q[k], q[(k + 1) % q.size()]);
      if (t && (!best || *t < *best)) best = t;
    }
    if (!best) {
      ++missing;
      continue;
    }
    sum += std::min(std::fabs(*best - *after[i]), kMisfitCapM);
    ++n;
  }
  *matched = n;
  return (sum + kMisfitCapM * missing) / std::max(1, n + missing);
}

}  // namespace

std::optional<double> median_range(std::vector<double> ranges_m) {
  if (ranges_m.empty()) return std::nullopt;
  const size_t mid = ranges_m.size() / 2;
  std::nth_element(ranges_m.begin(), ranges_m.begin() + static_cast<std::ptrdiff_t>(mid),
                   ranges_m.end());
  return ranges_m[mid];
}

RotationEstimate estimate_rotation(const std::vector<mapping::SonarMount>& mounts,
                                   const RangeProfile& before, const RangeProfile& after,
                                   double expected_abs_yaw_rad) {
  RotationEstimate out;
  const std::vector<Vec> pts = outline(mounts, before);
  if (pts.size() < 3) return out;
  const bool closed = closed_ring(mounts);
  const bool expected = expected_abs_yaw_rad >= kMinYawRad;
  const double lo = expected ? 0.6 * expected_abs_yaw_rad : kMinYawRad;
  const double hi = expected ? std::min(1.5 * expected_abs_yaw_rad, geo::kPi) : kMaxYawRad;
  // Best rotation of each direction: [0] clockwise (negative), [1] counter-clockwise.
  double cost[2] = {std::numeric_limits<double>::infinity(),
                    std::numeric_limits<double>::infinity()};
  double yaw[2] = {0.0, 0.0};
  int matched[2] = {0, 0};
  for (const double pivot : kPivotsM) {
    for (double a_rad = lo; a_rad <= hi + 1e-9; a_rad += kYawStepRad) {
      for (int dir = 0; dir < 2; ++dir) {
        const double y = dir == 0 ? -a_rad : a_rad;
        int m = 0;
        const double c = misfit(mounts, pts, closed, after, y, pivot, &m);
        if (c < cost[dir]) {
          cost[dir] = c;
          yaw[dir] = y;
          matched[dir] = m;
        }
      }
    }
  }
  // "It did not turn" (a robot on a stand, wheels in the air) is a hypothesis too.
  double still = std::numeric_limits<double>::infinity();
  for (const double pivot : kPivotsM) {
    int m = 0;
    still = std::min(still, misfit(mounts, pts, closed, after, 0.0, pivot, &m));
  }
  const int b = cost[1] < cost[0] ? 1 : 0;
  out.yaw_rad = yaw[b];
  out.cost_m = cost[b];
  out.mirror_cost_m = cost[1 - b];
  out.still_cost_m = still;
  out.matched = matched[b];
  const auto clearly_below = [](double c, double other) {
    return c < other * (2.0 / 3.0) && other - c >= 0.02;
  };
  out.known = out.matched >= 3 && clearly_below(out.cost_m, out.mirror_cost_m) &&
              clearly_below(out.cost_m, still);
  return out;
}

}  // namespace hm::check
