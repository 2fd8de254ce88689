// World: coordinate transforms, ray casting and disc collision queries (loading: world_loader.cpp).
#include "hm/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace hm {
namespace sim {

World::World(int width_cells, int height_cells, double resolution_m, Pose2 origin,
             std::vector<int16_t> cells, MapMode mode, double occupied_thresh, double free_thresh)
    : width_(width_cells),
      height_(height_cells),
      resolution_m_(resolution_m),
      origin_(origin),
      cos_origin_(std::cos(origin.theta_rad)),
      sin_origin_(std::sin(origin.theta_rad)),
      mode_(mode),
      occupied_thresh_(occupied_thresh),
      free_thresh_(free_thresh),
      cells_(std::move(cells)) {
  if (width_ <= 0 || height_ <= 0 || !(resolution_m_ > 0.0) ||
      cells_.size() != static_cast<size_t>(width_) * static_cast<size_t>(height_))
    throw std::invalid_argument("hm::sim::World: cell vector does not match the size");
  rebuild_solid();
}

void World::rebuild_solid() {
  solid_.resize(cells_.size());
  const double occ_limit = 100.0 * occupied_thresh_;
  for (size_t i = 0; i < cells_.size(); ++i)
    solid_[i] = (cells_[i] > occ_limit && cells_[i] <= kCellOccupied) ? 1 : 0;
  // Chamfer (1, sqrt 2) distance transform in two passes; the area outside the map is solid.
  const size_t w = static_cast<size_t>(width_), h = static_cast<size_t>(height_);
  std::vector<float>& d = clearance_cells_;
  d.assign(cells_.size(), 0.0f);
  const float diag = 1.41421356f;
  for (size_t y = 0; y < h; ++y)
    for (size_t x = 0; x < w; ++x) {
      const size_t i = y * w + x;
      if (solid_[i]) continue;
      float v = static_cast<float>(std::min({x + 1, y + 1, w - x, h - y}));
      if (x > 0) v = std::min(v, d[i - 1] + 1.0f);
      if (y > 0) {
        v = std::min(v, d[i - w] + 1.0f);
        if (x > 0) v = std::min(v, d[i - w - 1] + diag);
        if (x + 1 < w) v = std::min(v, d[i - w + 1] + diag);
      }
      d[i] = v;
    }
  for (size_t y = h; y-- > 0;)
    for (size_t x = w; x-- > 0;) {
      const size_t i = y * w + x;
      float v = d[i];
      if (x + 1 < w) v = std::min(v, d[i + 1] + 1.0f);
      if (y + 1 < h) {
        v = std::min(v, d[i + w] + 1.0f);
        if (x + 1 < w) v = std::min(v, d[i + w + 1] + diag);
        if (x > 0) v = std::min(v, d[i + w - 1] + diag);
      }
      d[i] = v;
    }
  for (float& v : d) v /= 1.0824f;  // chamfer overestimates Euclid by at most 8.24 %
}

int16_t World::cell(int ix, int iy) const {
  if (ix < 0 || iy < 0 || ix >= width_ || iy >= height_) return kCellUnknown;
  return cells_[static_cast<size_t>(iy) * static_cast<size_t>(width_) + static_cast<size_t>(ix)];
}

bool World::is_solid(int ix, int iy) const {
  if (ix < 0 || iy < 0 || ix >= width_ || iy >= height_) return true;
  return solid_[static_cast<size_t>(iy) * static_cast<size_t>(width_) + static_cast<size_t>(ix)] !=
         0;
}

void World::world_to_map(double x_m, double y_m, double& mx_m, double& my_m) const {
  const double dx = x_m - origin_.x_m;
  const double dy = y_m - origin_.y_m;
  mx_m = cos_origin_ * dx + sin_origin_ * dy;
  my_m = -sin_origin_ * dx + cos_origin_ * dy;
}

void World::map_to_world(double mx_m, double my_m, double& x_m, double& y_m) const {
  x_m = origin_.x_m + cos_origin_ * mx_m - sin_origin_ * my_m;
  y_m = origin_.y_m + sin_origin_ * mx_m + cos_origin_ * my_m;
}

namespace {

// floor(v) as an int, saturated to +-2^30 (far outside any map) so that huge or non-finite
// coordinates cannot overflow the conversion.
int floor_to_cell(double v) {
  constexpr double kLimit = 1073741824.0;
  if (!(v > -kLimit)) return -static_cast<int>(kLimit);
  if (v >= kLimit) return static_cast<int>(kLimit);
  return static_cast<int>(std::floor(v));
}

}  // namespace

bool World::cell_of(double x_m, double y_m, int& ix, int& iy) const {
  double mx, my;
  world_to_map(x_m, y_m, mx, my);
  ix = floor_to_cell(mx / resolution_m_);
  iy = floor_to_cell(my / resolution_m_);
  return ix >= 0 && iy >= 0 && ix < width_ && iy < height_;
}

bool World::point_solid(double x_m, double y_m) const {
  int ix, iy;
  cell_of(x_m, y_m, ix, iy);
  return is_solid(ix, iy);
}

bool World::disc_free(double x_m, double y_m, double radius_m) const {
  double mx, my;
  world_to_map(x_m, y_m, mx, my);
  const double cx = mx / resolution_m_;
  const double cy = my / resolution_m_;
  const double r = radius_m / resolution_m_;
  const double r2 = r * r;
  {
    const int cx_i = static_cast<int>(std::floor(cx)), cy_i = static_cast<int>(std::floor(cy));
    if (cx_i >= 0 && cy_i >= 0 && cx_i < width_ && cy_i < height_) {
      // Fast path: the point is within sqrt(2)/2 of its cell centre, a solid square's points
      // within sqrt(2)/2 of theirs.
      const float c = clearance_cells_[static_cast<size_t>(cy_i) * static_cast<size_t>(width_) +
                                       static_cast<size_t>(cx_i)];
      if (static_cast<double>(c) - 1.41421357 - 1e-3 > r) return true;
    }
  }
  const int x0 = static_cast<int>(std::floor(cx - r));
  const int x1 = static_cast<int>(std::floor(cx + r));
  const int y0 = static_cast<int>(std::floor(cy - r));
  const int y1 = static_cast<int>(std::floor(cy + r));
  for (int iy = y0; iy <= y1; ++iy) {
    const double ddy = std::max({static_cast<double>(iy) - cy, 0.0, cy - (iy + 1.0)});
    if (ddy * ddy >= r2) continue;
    for (int ix = x0; ix <= x1; ++ix) {
      if (!is_solid(ix, iy)) continue;
      const double ddx = std::max({static_cast<double>(ix) - cx, 0.0, cx - (ix + 1.0)});
      if (ddx * ddx + ddy * ddy < r2) return false;
    }
  }
  return true;
}

RayHit World::raycast(double x_m, double y_m, double theta_rad, double max_range_m,
                      int normal_window_cells, bool with_normal) const {
  RayHit out;
  double mx, my;
  world_to_map(x_m, y_m, mx, my);
  const double ang = theta_rad - origin_.theta_rad;
  const double dx = std::cos(ang);
  const double dy = std::sin(ang);
  const double px = mx / resolution_m_;
  const double py = my / resolution_m_;
  int ix = static_cast<int>(std::floor(px));
  int iy = static_cast<int>(std::floor(py));
  const double inf = std::numeric_limits<double>::infinity();
  const int step_x = dx > 0 ? 1 : -1;
  const int step_y = dy > 0 ? 1 : -1;
  const double delta_x = dx != 0.0 ? 1.0 / std::fabs(dx) : inf;
  const double delta_y = dy != 0.0 ? 1.0 / std::fabs(dy) : inf;
  double next_x = dx != 0.0 ? (dx > 0 ? (ix + 1.0 - px) : (px - ix)) * delta_x : inf;
  double next_y = dy != 0.0 ? (dy > 0 ? (iy + 1.0 - py) : (py - iy)) * delta_y : inf;
  const double max_t = max_range_m / resolution_m_;
  double t = 0.0;
  double face_x = -dx, face_y = -dy;  // normal when starting inside a solid cell
  while (!is_solid(ix, iy)) {
    if (next_x < next_y) {
      t = next_x;
      next_x += delta_x;
      ix += step_x;
      face_x = -step_x;
      face_y = 0.0;
    } else {
      t = next_y;
      next_y += delta_y;
      iy += step_y;
      face_x = 0.0;
      face_y = -step_y;
    }
    if (t > max_t) return out;
  }
  out.hit = true;
  out.range_m = t * resolution_m_;
  out.ix = ix;
  out.iy = iy;
  if (!with_normal) return out;
  // Normal: over a disc of normal_window_cells around the hit point, cells the ray's side can
  // reach pull along +offset, all others (walls and whatever lies behind them) along -offset
  // (see the notes at the end).
  const double hx = px + t * dx, hy = py + t * dy;
  const int k = std::max(1, normal_window_cells);
  const int side = 2 * k + 1;
  const int bx = static_cast<int>(std::floor(hx)) - k, by = static_cast<int>(std::floor(hy)) - k;
  // Scratch kept per thread: a sweep casts thousands of rays, none of which allocates.
  thread_local std::vector<uint8_t> reach;
  thread_local std::vector<int> queue;
  reach.assign(static_cast<size_t>(side * side), 0);
  queue.clear();
  const int ex = ix + static_cast<int>(face_x) - bx, ey = iy + static_cast<int>(face_y) - by;
  if (ex >= 0 && ey >= 0 && ex < side && ey < side && !is_solid(ex + bx, ey + by)) {
    reach[static_cast<size_t>(ey * side + ex)] = 1;
    queue.push_back(ey * side + ex);
  }
  for (size_t q = 0; q < queue.size(); ++q) {
    const int cx = queue[q] % side, cy = queue[q] / side;
    const int nbr[4][2] = {{cx + 1, cy}, {cx - 1, cy}, {cx, cy + 1}, {cx, cy - 1}};
    for (const auto& nb : nbr) {
      if (nb[0] < 0 || nb[1] < 0 || nb[0] >= side || nb[1] >= side) continue;
      const size_t at = static_cast<size_t>(nb[1] * side + nb[0]);
      if (reach[at] || is_solid(nb[0] + bx, nb[1] + by)) continue;
      reach[at] = 1;
      queue.push_back(nb[1] * side + nb[0]);
    }
  }
  double nx = 0.0, ny = 0.0;
  const double k2 = static_cast<double>(k) * k;
  for (int cy = 0; cy < side; ++cy)
    for (int cx = 0; cx < side; ++cx) {
      const double ox = bx + cx + 0.5 - hx, oy = by + cy + 0.5 - hy;
      if (ox * ox + oy * oy > k2) continue;
      const double sign = reach[static_cast<size_t>(cy * side + cx)] ? 1.0 : -1.0;
      nx += sign * ox;
      ny += sign * oy;
    }
  const double len = std::hypot(nx, ny);
  if (len < 1e-9 || (nx * -dx + ny * -dy) <= 0.0) {
    nx = face_x;
    ny = face_y;
  } else {
    nx /= len;
    ny /= len;
  }
  out.normal_x = cos_origin_ * nx - sin_origin_ * ny;
  out.normal_y = sin_origin_ * nx + cos_origin_ * ny;
  return out;
}

size_t World::count(int16_t value) const {
  return static_cast<size_t>(std::count(cells_.begin(), cells_.end(), value));
}

}  // namespace sim
}  // namespace hm

// Notes
// - Surface normals: n is the sum, over the cells whose centres lie within normal_window_cells of
//   the hit point, of +offset for free cells reachable (4-connected, inside the window) from the
//   free cell the ray arrived through, and -offset for all other cells, offset = cell centre - hit
//   point. For a straight boundary through the hit point both halves of the disc pull along the
//   normal and the components along the wall cancel, also for walls rasterised at an angle (the
//   staircase averages out; worst error seen over wall angles 0-90 degrees on a raster: about 4
//   degrees with a 7-cell window, under 8 with 5 (the default), 15 with 3). Space behind a thin
//   wall is not reachable, so it counts as wall and does not cancel the front side. At an inside
//   corner n points along the bisector, which makes corners echo like the corner reflectors they
//   are. A degenerate sum (or one facing away from the ray) falls back to the face of the cell the
//   ray entered.
// - disc_free's fast path uses a chamfer (1, sqrt 2) distance transform divided by its worst-case
//   overestimate of the Euclidean distance (sqrt(4 - 2 sqrt 2) = 1.0824), so it only answers
//   "free" when the exact disc-against-squares test would; near walls the exact test runs.
