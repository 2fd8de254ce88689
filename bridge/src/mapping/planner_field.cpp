/// @file
/// Clearance, cost grid, escape corridor and bucket-queue Dijkstra (see planner_field.hpp).
#include "hm/bridge/mapping/planner_field.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace hm::mapping {

namespace {

constexpr uint8_t kOcc = static_cast<uint8_t>(CellClass::Occupied);
constexpr uint8_t kUnk = static_cast<uint8_t>(CellClass::Unknown);
constexpr uint8_t kNone = 8;
constexpr int32_t kDirs[8][2] = {{1, 0}, {-1, 0}, {0, 1},  {0, -1},
                                 {1, 1}, {1, -1}, {-1, 1}, {-1, -1}};

inline uint8_t sat_add(uint8_t a, uint32_t b) {
  return static_cast<uint8_t>(std::min<uint32_t>(255u, a + b));
}

/// One block of relax_from_row: dst[i] = min(dst[i], src[i + 1] + kStepCost, src[i] + kDiagCost,
/// src[i + 2] + kDiagCost) for i < kBlock (src points one cell before dst's column).
constexpr size_t kBlock = 16;
inline void relax_block(uint8_t* __restrict dst, const uint8_t* __restrict src) {
  for (size_t i = 0; i < kBlock; ++i) {
    const uint32_t straight = std::min<uint32_t>(255u, uint32_t(src[i + 1]) + kStepCost);
    const uint32_t diag =
        std::min<uint32_t>(255u, uint32_t(std::min(src[i], src[i + 2])) + kDiagCost);
    dst[i] = static_cast<uint8_t>(std::min<uint32_t>(dst[i], std::min(straight, diag)));
  }
}

/// row[i] = min(row[i], nb[i] + kStepCost, nb[i -/+ 1] + kDiagCost) for i in [0, n), the diagonal
/// terms only where the neighbour exists (0 < i, i < n - 1). row and nb are distinct rows.
void relax_from_row(uint8_t* row, const uint8_t* nb, size_t n) {
  if (n == 0) return;
  row[0] = std::min(row[0], sat_add(nb[0], kStepCost));
  if (n > 1) row[0] = std::min(row[0], sat_add(nb[1], kDiagCost));
  if (n < 2) return;
  // Interior cells 1 .. n - 2 have both diagonals: whole blocks, then the rest one by one.
  size_t i = 1;
  for (; i + kBlock <= n - 1; i += kBlock) relax_block(row + i, nb + i - 1);
  for (; i + 1 < n; ++i) {
    row[i] = std::min(row[i], sat_add(nb[i], kStepCost));
    row[i] = std::min(row[i], sat_add(std::min(nb[i - 1], nb[i + 1]), kDiagCost));
  }
  row[n - 1] = std::min(row[n - 1], sat_add(nb[n - 1], kStepCost));
  row[n - 1] = std::min(row[n - 1], sat_add(nb[n - 2], kDiagCost));
}

inline uint32_t units(double cells) {
  return static_cast<uint32_t>(std::lround(cells * kStepCost));
}

}  // namespace

void clearance_field(const ClassGridView& grid, std::vector<uint8_t>& out) {
  const int32_t w = grid.width;
  const int32_t h = grid.height;
  out.assign(size_t(std::max(w, 0)) * size_t(std::max(h, 0)), 255);
  // Only cells within 255 units of an Occupied cell can get below 255: the passes run over the
  // Occupied cells' bounding box grown by that much, not over the whole (chunk-grown) map.
  int32_t x0 = w;
  int32_t y0 = h;
  int32_t x1 = -1;
  int32_t y1 = -1;
  for (int32_t y = 0; y < h; ++y) {
    const uint8_t* row = grid.cells + int64_t(y) * w;
    for (int32_t x = 0; x < w; ++x) {
      if (row[x] == kOcc) {
        out[size_t(int64_t(y) * w + x)] = 0;
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
    }
  }
  if (x1 < 0) {
    return;
  }
  const int32_t reach = 255 / int32_t(kStepCost) + 1;
  x0 = std::max(0, x0 - reach);
  y0 = std::max(0, y0 - reach);
  x1 = std::min(w - 1, x1 + reach);
  y1 = std::min(h - 1, y1 + reach);
  // Forward pass: south-west, south, south-east (the row below, final for this pass), then west
  // (this row, left to right). Backward pass: north-west, north, north-east, then east. The
  // neighbour row's three terms are taken over the whole row first, in blocks the compiler turns
  // into vector code, then the in-row term as a scan: min is exact, so this is the per-cell
  // recurrence's result to the byte.
  const size_t n = size_t(x1 - x0 + 1);
  for (int32_t y = y0; y <= y1; ++y) {
    uint8_t* row = out.data() + int64_t(y) * w + x0;
    if (y > y0) relax_from_row(row, row - w, n);
    for (size_t i = 1; i < n; ++i) row[i] = std::min(row[i], sat_add(row[i - 1], kStepCost));
  }
  for (int32_t y = y1; y >= y0; --y) {
    uint8_t* row = out.data() + int64_t(y) * w + x0;
    if (y < y1) relax_from_row(row, row + w, n);
    for (size_t i = n - 1; i > 0; --i)
      row[i - 1] = std::min(row[i - 1], sat_add(row[i], kStepCost));
  }
}

void make_cost_grid(const ClassGridView& cls, const std::vector<uint8_t>& clearance,
                    const CostParams& p, CostGrid& out) {
  PlannerGrid& g = out.grid;
  g.width = cls.width;
  g.height = cls.height;
  g.origin_x = cls.origin_x;
  g.origin_y = cls.origin_y;
  const size_t n = clearance.size();
  g.blocked.assign(n, 0);
  out.penalty.assign(n, 0);
  const uint32_t hard = units(p.blocked_radius_cells);
  const uint32_t soft = std::max(hard + 1, units(p.soft_radius_cells));
  for (size_t i = 0; i < n; ++i) {
    const uint32_t c = clearance[i];
    if (c <= hard || (p.unknown_blocked && cls.cells[i] == kUnk)) {
      g.blocked[i] = 1;
    } else if (c < soft) {
      out.penalty[i] = static_cast<uint8_t>(uint32_t(p.soft_penalty) * (soft - c) / (soft - hard));
    }
  }
}

bool carve_escape(const ClassGridView& cls, Cell start, int32_t max_steps, CostGrid& g) {
  PlannerGrid& pg = g.grid;
  const int32_t sx = start.x - pg.origin_x;
  const int32_t sy = start.y - pg.origin_y;
  if (sx < 0 || sy < 0 || sx >= pg.width || sy >= pg.height) {
    return false;
  }
  // The start cell itself may be blocked: the search always allows it. Only its way out matters.
  bool has_exit = false;
  for (const auto& d : kDirs) {
    has_exit = has_exit || pg.free(Cell{start.x + d[0], start.y + d[1]});
  }
  if (has_exit) {
    return true;
  }
  // Breadth-first over non-Occupied known cells, parents kept in a window around the start.
  const int32_t side = 2 * max_steps + 1;
  std::vector<int32_t> parent(size_t(side) * size_t(side), -2);  // window index; -1 = the start
  auto win = [&](int32_t x, int32_t y) {
    return (y - sy + max_steps) * side + (x - sx + max_steps);
  };
  std::vector<int32_t> ring{win(sx, sy)};
  parent[size_t(ring[0])] = -1;
  for (int32_t step = 0; step < max_steps && !ring.empty(); ++step) {
    std::vector<int32_t> next;
    for (const int32_t cur : ring) {
      const int32_t cx = sx + cur % side - max_steps;
      const int32_t cy = sy + cur / side - max_steps;
      for (const auto& d : kDirs) {
        const int32_t nx = cx + d[0];
        const int32_t ny = cy + d[1];
        if (nx < 0 || ny < 0 || nx >= pg.width || ny >= pg.height) continue;
        const int32_t wi = win(nx, ny);
        const int64_t ni = int64_t(ny) * pg.width + nx;
        const uint8_t k = cls.cells[size_t(ni)];
        if (k == kOcc || k == kUnk || parent[size_t(wi)] != -2) continue;
        parent[size_t(wi)] = cur;
        if (pg.blocked[size_t(ni)] == 0) {
          for (int32_t i = cur; parent[size_t(i)] != -1; i = parent[size_t(i)]) {
            const int64_t li =
                int64_t(sy + i / side - max_steps) * pg.width + (sx + i % side - max_steps);
            pg.blocked[size_t(li)] = 0;
            g.penalty[size_t(li)] = 255;
          }
          return true;
        }
        next.push_back(wi);
      }
    }
    ring.swap(next);
  }
  return false;
}

namespace {

// Every cell after a that the segment between the centres of a and b touches is free with a
// penalty of at most bound (the supercover walk of planner.cpp's line_of_sight).
bool clear_segment(const CostGrid& g, Cell a, Cell b, uint32_t bound) {
  auto ok = [&](int32_t x, int32_t y) {
    const Cell c{x, y};
    const size_t i = size_t(int64_t(y - g.grid.origin_y) * g.grid.width + (x - g.grid.origin_x));
    return g.grid.free(c) && g.penalty[i] <= bound;
  };
  int32_t x = a.x;
  int32_t y = a.y;
  const int32_t dx = std::abs(b.x - a.x);
  const int32_t dy = std::abs(b.y - a.y);
  const int32_t sx = b.x > a.x ? 1 : -1;
  const int32_t sy = b.y > a.y ? 1 : -1;
  int32_t ix = 0;
  int32_t iy = 0;
  while (ix < dx || iy < dy) {
    const int64_t lhs = int64_t(1 + 2 * ix) * dy;
    const int64_t rhs = int64_t(1 + 2 * iy) * dx;
    if (lhs == rhs) {
      if (!ok(x + sx, y) || !ok(x, y + sy)) return false;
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
    if (!ok(x, y)) return false;
  }
  return true;
}

}  // namespace

std::vector<Cell> simplify_costed(const CostGrid& g, const std::vector<Cell>& path,
                                  std::size_t max_waypoints) {
  std::vector<Cell> out;
  if (path.size() < 2) {
    return out;
  }
  auto penalty = [&](const Cell& c) -> uint32_t {
    if (!g.grid.free(c)) return 255;
    const size_t i =
        size_t(int64_t(c.y - g.grid.origin_y) * g.grid.width + (c.x - g.grid.origin_x));
    return g.penalty[i];
  };
  size_t anchor = 0;
  uint32_t worst = 0;  // costliest path cell after the anchor, up to the cell tested
  for (size_t i = 1; i + 1 < path.size() && out.size() < max_waypoints; ++i) {
    worst = std::max(worst, std::max(penalty(path[i]), penalty(path[i + 1])));
    if (!clear_segment(g, path[anchor], path[i + 1], worst)) {
      out.push_back(path[i]);
      anchor = i;
      worst = 0;
    }
  }
  if (out.size() < max_waypoints) {
    out.push_back(path.back());
  }
  return out;
}

void DistanceField::reset(const CostGrid& g, Cell start) {
  g_ = &g;
  const PlannerGrid& pg = g.grid;
  const size_t n = pg.blocked.size();
  cost_.assign(n, kUnreached);
  settled_.assign(n, 0);
  parent_.assign(n, kNone);
  buckets_.resize(kDiagCost + 256);
  for (auto& b : buckets_) b.clear();
  cur_ = 0;
  open_ = 0;
  start_ = -1;
  const int32_t sx = start.x - pg.origin_x;
  const int32_t sy = start.y - pg.origin_y;
  if (sx < 0 || sy < 0 || sx >= pg.width || sy >= pg.height) {
    return;
  }
  start_ = int64_t(sy) * pg.width + sx;
  cost_[size_t(start_)] = 0;
  buckets_[0].push_back(int32_t(start_));
  open_ = 1;
}

void DistanceField::relax(int64_t from, uint32_t c) {
  const PlannerGrid& pg = g_->grid;
  const int32_t w = pg.width;
  const int32_t x = int32_t(from % w);
  const int32_t y = int32_t(from / w);
  auto ok = [&](int32_t nx, int32_t ny) {
    if (nx < 0 || ny < 0 || nx >= w || ny >= pg.height) return false;
    const int64_t i = int64_t(ny) * w + nx;
    return i == start_ || pg.blocked[size_t(i)] == 0;
  };
  for (uint8_t k = 0; k < 8; ++k) {
    const int32_t nx = x + kDirs[k][0];
    const int32_t ny = y + kDirs[k][1];
    const bool diag = kDirs[k][0] != 0 && kDirs[k][1] != 0;
    if (!ok(nx, ny) || (diag && (!ok(nx, y) || !ok(x, ny)))) continue;
    const int64_t ni = int64_t(ny) * w + nx;
    if (settled_[size_t(ni)] != 0) continue;
    const uint32_t nc = c + (diag ? kDiagCost : kStepCost) + g_->penalty[size_t(ni)];
    if (nc < cost_[size_t(ni)]) {
      cost_[size_t(ni)] = nc;
      parent_[size_t(ni)] = k;
      buckets_[nc % buckets_.size()].push_back(int32_t(ni));
      ++open_;
    }
  }
}

bool DistanceField::next(int64_t& index, uint32_t& cost) {
  while (open_ > 0) {
    std::vector<int32_t>& b = buckets_[cur_ % buckets_.size()];
    while (!b.empty()) {
      const int64_t i = b.back();
      b.pop_back();
      --open_;
      if (settled_[size_t(i)] != 0 || cost_[size_t(i)] != cur_) continue;  // stale entry
      settled_[size_t(i)] = 1;
      relax(i, cur_);
      index = i;
      cost = cur_;
      return true;
    }
    ++cur_;
  }
  return false;
}

void DistanceField::finish() {
  int64_t i = 0;
  uint32_t c = 0;
  while (next(i, c)) {
  }
}

std::vector<Cell> DistanceField::path_to(int64_t index) const {
  std::vector<Cell> out;
  if (g_ == nullptr || index < 0 || size_t(index) >= settled_.size() ||
      settled_[size_t(index)] == 0) {
    return out;
  }
  const PlannerGrid& pg = g_->grid;
  for (int64_t i = index;;) {
    const int32_t x = int32_t(i % pg.width);
    const int32_t y = int32_t(i / pg.width);
    out.push_back(Cell{pg.origin_x + x, pg.origin_y + y});
    const uint8_t k = parent_[size_t(i)];
    if (i == start_ || k == kNone) break;
    i = int64_t(y - kDirs[k][1]) * pg.width + (x - kDirs[k][0]);
  }
  std::reverse(out.begin(), out.end());
  return out;
}

}  // namespace hm::mapping

// Design notes.
// Clearance instead of a disk per Occupied cell: one two-pass chamfer transform (weights 10 / 14,
// within 8 % of the Euclidean distance) costs the same whatever the number of obstacles, and one
// field serves every inflation radius the explorer tries (nominal, narrower, wider) and the soft
// band. The band's penalty keeps paths in the middle of a door or corridor without closing it:
// the hard radius is only the robot's own radius plus half a cell (the Occupied cell's half-width).
// Integer costs make Dijkstra a bucket queue (Dial): a move costs at most kDiagCost + 255, so
// kDiagCost + 256 circular buckets hold every open cost; push and pop are O(1). Handing out cells
// one by one lets the explorer stop once no unsettled cell can beat its best goal, which on a big
// map settles a small part of the grid.
// The escape corridor: the map's walls are smeared by the sonar cone, so the robot's centre can
// stand in the blocked band although it touches nothing; without a way out every goal would look
// unreachable. The corridor runs through known, non-Occupied cells only and is short (the caller
// bounds it), so it never opens a passage the robot could not physically be in.
