// Synthetic worlds for the slam tests: walls as segments, a cone ray-caster that answers like an
// HC-SR04 (the nearest surface anywhere across the cone), a ring of eight sonars, and a map whose
// occupied cells are exactly the cells the walls cross.
#pragma once
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <utility>
#include <vector>

#include "hm/bridge/mapping/global_map.hpp"
#include "hm/bridge/slam/pseudo_scan.hpp"

namespace hm::slam::test {

struct Segment {
  double x0, y0, x1, y1;
};

/// A deterministic noise source (LCG), uniform in [-1, 1].
class Noise {
 public:
  explicit Noise(uint32_t seed) : s_(seed) {}
  double next() {
    s_ = s_ * 1664525u + 1013904223u;
    return double(s_ >> 8) / double(1u << 24) * 2.0 - 1.0;
  }

 private:
  uint32_t s_;
};

/// Distance along the ray (x, y, phi) to segment s, or infinity.
inline double ray_hit(double x, double y, double phi, const Segment& s) {
  const double dx = std::cos(phi), dy = std::sin(phi);
  const double ex = s.x1 - s.x0, ey = s.y1 - s.y0;
  const double den = dx * ey - dy * ex;
  if (std::fabs(den) < 1e-12) return std::numeric_limits<double>::infinity();
  const double t = ((s.x0 - x) * ey - (s.y0 - y) * ex) / den;
  const double u = ((s.x0 - x) * dy - (s.y0 - y) * dx) / den;
  if (t <= 0.0 || u < 0.0 || u > 1.0) return std::numeric_limits<double>::infinity();
  return t;
}

/// Range of a cone of half-angle ha at sensor pose s: the nearest hit over 41 rays across it;
/// negative for no echo within max_m.
inline double cone_range(const std::vector<Segment>& walls, const geo::Pose2& s, double ha,
                         double max_m = 3.0) {
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 40; ++k) {
    const double phi = s.theta_rad - ha + 2.0 * ha * k / 40.0;
    for (const Segment& w : walls) best = std::min(best, ray_hit(s.x_m, s.y_m, phi, w));
  }
  return best <= max_m ? best : -1.0;
}

/// Eight sonars on a 0.1 m ring, 45 degrees apart, 15 degree half-angle.
inline std::vector<mapping::SonarMount> ring_mounts() {
  std::vector<mapping::SonarMount> m;
  for (int i = 0; i < 8; ++i) {
    const double a = i * geo::kPi / 4.0;
    m.push_back(mapping::SonarMount{0.1 * std::cos(a), 0.1 * std::sin(a), a, 0.2618});
  }
  return m;
}

/// One firing of every mount from robot pose p, ranges with uniform noise of +-noise_m.
inline std::vector<mapping::RangeReading> fire(const std::vector<Segment>& walls,
                                               const std::vector<mapping::SonarMount>& mounts,
                                               const geo::Pose2& p, Noise& noise, double noise_m) {
  std::vector<mapping::RangeReading> out;
  for (size_t i = 0; i < mounts.size(); ++i) {
    const mapping::SonarMount& m = mounts[i];
    const geo::Pose2 s = geo::compose(p, geo::Pose2{m.x_m, m.y_m, m.theta_rad});
    const double r = cone_range(walls, s, m.half_angle_rad);
    mapping::RangeReading rr;
    rr.sensor_index = static_cast<uint8_t>(i);
    rr.echo = r > 0.0;
    rr.range_m = r > 0.0 ? r + noise_m * noise.next() : 0.0;
    out.push_back(rr);
  }
  return out;
}

/// Marks every map cell a wall crosses occupied (log-odds +3, above the 0.65 threshold).
inline void draw_walls(mapping::GlobalMap& map, const std::vector<Segment>& walls) {
  std::set<std::pair<int32_t, int32_t>> cells;
  for (const Segment& w : walls) {
    const double len = std::hypot(w.x1 - w.x0, w.y1 - w.y0);
    const int n = static_cast<int>(std::ceil(len / 0.005)) + 1;
    for (int k = 0; k <= n; ++k) {
      const double t = double(k) / n;
      const mapping::Cell c = map.cell_of(w.x0 + t * (w.x1 - w.x0), w.y0 + t * (w.y1 - w.y0));
      cells.insert({c.x, c.y});
    }
  }
  for (const auto& [x, y] : cells) map.add_logodds(mapping::Cell{x, y}, 3.0);
}

/// A 4 x 3 m room with a box, a pillar and an angled wall: features in every direction.
inline std::vector<Segment> room_walls() {
  return {{-2.0, -1.5, 2.0, -1.5},  {2.0, -1.5, 2.0, 1.5}, {2.0, 1.5, -2.0, 1.5},
          {-2.0, 1.5, -2.0, -1.5},  {0.8, 0.4, 1.2, 0.4},  {1.2, 0.4, 1.2, 0.8},
          {1.2, 0.8, 0.8, 0.8},     {0.8, 0.8, 0.8, 0.4},  {-1.2, -0.9, -0.9, -0.9},
          {-0.9, -0.9, -0.9, -0.6}, {-2.0, 0.7, -1.3, 1.5}};
}

/// A straight 1.2 m wide corridor along x, 30 m long, nothing in it.
inline std::vector<Segment> corridor_walls() {
  return {{-15.0, -0.6, 15.0, -0.6}, {-15.0, 0.6, 15.0, 0.6}};
}

/// Gathers the batches fired along a straight drive of path_m from start (steps of step_m) into a
/// pseudo-scan (anchor = the true end pose).
inline PseudoScan drive_scan(const std::vector<Segment>& walls, const geo::Pose2& start,
                             double path_m, double turn_rad, int steps, Noise& noise,
                             double noise_m) {
  const std::vector<mapping::SonarMount> mounts = ring_mounts();
  WindowConfig wc;
  wc.path_m = 100.0;  // the test decides when the stretch ends
  wc.turn_rad = 100.0;
  wc.max_s = 1e9;
  wc.max_readings = 100000;
  ScanWindow w(wc);
  for (int k = 0; k <= steps; ++k) {
    const double f = double(k) / steps;
    const double th = start.theta_rad + turn_rad * f;
    const geo::Pose2 p{start.x_m + path_m * f * std::cos(start.theta_rad),
                       start.y_m + path_m * f * std::sin(start.theta_rad), th};
    const std::vector<mapping::RangeReading> r = fire(walls, mounts, p, noise, noise_m);
    w.add(0.1 * k, p, mounts, r.data(), r.size());
  }
  return w.take();
}

}  // namespace hm::slam::test
