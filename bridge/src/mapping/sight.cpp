/// @file
/// Ray fans, sight test and looked-at marking (see sight.hpp).
#include "hm/bridge/mapping/sight.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace hm::mapping {

namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr uint8_t kFree = static_cast<uint8_t>(CellClass::Free);
constexpr uint8_t kOcc = static_cast<uint8_t>(CellClass::Occupied);

void add_step(std::vector<RayStep>& out, int32_t x, int32_t y) {
  RayStep s;
  s.dx = static_cast<int16_t>(x);
  s.dy = static_cast<int16_t>(y);
  s.dist_cells = static_cast<float>(std::sqrt(double(x) * x + double(y) * y));
  out.push_back(s);
}

// Supercover walk from (0, 0) to (ex, ey), the same stepping as planner.cpp's line_of_sight.
void supercover(std::vector<RayStep>& out, int32_t ex, int32_t ey) {
  int32_t x = 0;
  int32_t y = 0;
  const int32_t dx = std::abs(ex);
  const int32_t dy = std::abs(ey);
  const int32_t sx = ex > 0 ? 1 : -1;
  const int32_t sy = ey > 0 ? 1 : -1;
  int32_t ix = 0;
  int32_t iy = 0;
  while (ix < dx || iy < dy) {
    const int64_t lhs = int64_t(1 + 2 * ix) * dy;
    const int64_t rhs = int64_t(1 + 2 * iy) * dx;
    if (lhs == rhs) {
      add_step(out, x + sx, y);
      add_step(out, x, y + sy);
      x += sx;
      y += sy;
      ++ix;
      ++iy;
    } else if (lhs < rhs) {
      x += sx;
      ++ix;
    } else {
      y += sy;
      ++iy;
    }
    add_step(out, x, y);
  }
}

}  // namespace

RayFan::RayFan(int32_t range_cells, int32_t n_rays) : range_cells_(range_cells) {
  for (int32_t k = 0; k < n_rays; ++k) {
    const double a = kTwoPi * k / n_rays;
    const int32_t ex = static_cast<int32_t>(std::lround(range_cells * std::cos(a)));
    const int32_t ey = static_cast<int32_t>(std::lround(range_cells * std::sin(a)));
    supercover(steps_, ex, ey);
    first_.push_back(steps_.size());
    angle_rad_.push_back(std::atan2(double(ey), double(ex)));
  }
}

void SightGrid::reset(const ClassGridView& grid, double min_gap_cells, int32_t max_unknown_run) {
  grid_ = grid;
  min_gap_cells_ = min_gap_cells;
  max_unknown_run_ = max_unknown_run;
  memo_.assign(size_t(std::max(grid.width, 0)) * size_t(std::max(grid.height, 0)), 0);
}

Sight SightGrid::compute(int32_t x, int32_t y) const {
  const int32_t w = grid_.width;
  const int32_t h = grid_.height;
  const uint8_t k = grid_.cells[size_t(int64_t(y) * w + x)];
  if (k == kOcc) {
    return Sight::Blocked;
  }
  auto occ = [&](int32_t cx, int32_t cy) {
    return cx >= 0 && cy >= 0 && cx < w && cy < h &&
           grid_.cells[size_t(int64_t(cy) * w + cx)] == kOcc;
  };
  // Steps to the first Occupied cell in direction (dx, dy), or 0 when none within max_steps.
  auto reach = [&](int32_t dx, int32_t dy, int32_t max_steps) {
    for (int32_t s = 1; s <= max_steps; ++s) {
      if (occ(x + s * dx, y + s * dy)) return s;
    }
    return 0;
  };
  static const int32_t kAxes[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
  for (const auto& a : kAxes) {
    const double len = (a[0] != 0 && a[1] != 0) ? 1.41421356 : 1.0;
    // A gap of g free cells between two Occupied ones measures g * len; only g < min_gap / len
    // matters, so each side needs looking at most that far.
    const int32_t max_steps = static_cast<int32_t>(std::ceil(min_gap_cells_ / len));
    const int32_t da = reach(a[0], a[1], max_steps);
    if (da == 0) continue;
    const int32_t db = reach(-a[0], -a[1], max_steps);
    if (db != 0 && double(da + db - 1) * len < min_gap_cells_) {
      return Sight::Blocked;
    }
  }
  return k == kFree ? Sight::Clear : Sight::Unknown;
}

Sight SightGrid::at(int32_t x, int32_t y) {
  if (x < 0 || y < 0 || x >= grid_.width || y >= grid_.height) {
    return Sight::Blocked;
  }
  uint8_t& m = memo_[size_t(int64_t(y) * grid_.width + x)];
  if (m == 0) {
    m = static_cast<uint8_t>(1 + static_cast<uint8_t>(compute(x, y)));
  }
  return static_cast<Sight>(m - 1);
}

void mark_looked(SightGrid& sight, const RayFan& fan, Cell robot, double heading_rad,
                 const SonarRing& ring, int32_t max_unknown_run, CellLayer<uint8_t>& looked) {
  const ClassGridView& g = sight.grid();
  const int32_t rx = robot.x - g.origin_x;
  const int32_t ry = robot.y - g.origin_y;
  for (int32_t k = 0; k < fan.ray_count(); ++k) {
    if (ring.count > 0) {
      // Angle from the nearest sonar axis: one fmod per ray, not per cell.
      double rel = std::fmod(fan.angle_rad(k) - heading_rad, ring.spacing_rad);
      rel = rel < 0.0 ? rel + ring.spacing_rad : rel;
      if (std::min(rel, ring.spacing_rad - rel) > ring.half_angle_rad) continue;
    }
    int32_t unknown_run = 0;
    for (const RayStep* s = fan.begin(k); s != fan.end(k); ++s) {
      const int32_t x = rx + s->dx;
      const int32_t y = ry + s->dy;
      if (x < 0 || y < 0 || x >= g.width || y >= g.height) break;
      const int64_t i = int64_t(y) * g.width + x;
      const Sight seen = sight.at(x, y);
      if (g.cells[size_t(i)] != kOcc) {
        const uint8_t d = static_cast<uint8_t>(std::min(254.0f, std::round(s->dist_cells)));
        looked.at(i) = std::min(looked.at(i), d);
      }
      unknown_run = seen == Sight::Unknown ? unknown_run + 1 : 0;
      if (seen == Sight::Blocked || unknown_run > max_unknown_run) break;
    }
  }
}

}  // namespace hm::mapping

// Design notes.
// Looks are recorded on Unknown cells too, up to max_unknown_run of them into an unknown region: a
// cell that was in a cone within range and stayed unknown is not visible from there (behind a
// wall, at grazing incidence), and when a stray beam later maps it free (the model's leaks through
// walls) it is already known to have been looked at, so the explorer does not chase the leak.
// Unknown cells: the map has unknown speckle and, far out, unknown slivers between the beams of
// one sonar sweep; a ray crosses a short run of them (the explorer allows 0.1 m) but not an unknown
// region, whose far side nobody has seen.
// Why a gap test and not plain line of sight: the sonar's beam is a 30 degree cone whose first echo
// ends the reading, so it cannot look through a hole narrower than its beam; the map, though, has
// holes that are artefacts (wall cells mapped free where an echo was lost). A beam is let through a
// cell only when the free gap around it, along each grid axis, is at least min_gap_cells wide.
// The explorer uses the robot's width: a gap the robot cannot pass is not worth looking through.
// Cells with an Occupied cell on one side only (a cell along a wall) stay clear, so the floor next
// to a wall remains visible; the diagonal axes catch leaks in diagonal walls.
// The fan's rays end on a circle, so near the rim they are about one cell apart and every cell of
// the disc lies on or next to a ray; fewer rays (the viewpoint search uses 32) trade completeness
// for speed where one hit is enough.
// The cone filter uses the ray's direction only: a cell on a ray inside a cone counts as seen by
// that sonar. A looked-at distance is kept per cell in whole cells (254 at most, 255 = never),
// which is as precise as the map.
