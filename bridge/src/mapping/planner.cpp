/// @file
/// Inflation, A*, Dijkstra and path simplification (see planner.hpp).
#include "hm/bridge/mapping/planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace hm::mapping {

namespace {

constexpr double kSqrt2 = 1.41421356237309504880;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int32_t kDirs[8][2] = {{1, 0}, {-1, 0}, {0, 1},  {0, -1},
                                 {1, 1}, {1, -1}, {-1, 1}, {-1, -1}};

// Free test on local coordinates; the start cell (local index start) always counts as free.
bool free_local(const PlannerGrid& g, int64_t start, int32_t x, int32_t y) {
  if (x < 0 || y < 0 || x >= g.width || y >= g.height) {
    return false;
  }
  const int64_t i = int64_t(y) * g.width + x;
  return i == start || g.blocked[size_t(i)] == 0;
}

// Move from (x, y) by d allowed? Diagonals need both side cells free.
bool move_ok(const PlannerGrid& g, int64_t start, int32_t x, int32_t y, const int32_t* d) {
  if (!free_local(g, start, x + d[0], y + d[1])) {
    return false;
  }
  if (d[0] != 0 && d[1] != 0) {
    return free_local(g, start, x + d[0], y) && free_local(g, start, x, y + d[1]);
  }
  return true;
}

double octile(int32_t dx, int32_t dy) {
  const int32_t ax = std::abs(dx);
  const int32_t ay = std::abs(dy);
  return double(std::max(ax, ay) - std::min(ax, ay)) + kSqrt2 * double(std::min(ax, ay));
}

}  // namespace

double move_cost(int32_t dx, int32_t dy) {
  return (dx != 0 && dy != 0) ? kSqrt2 : 1.0;
}

PlannerGrid make_inflated_grid(const ClassGridView& grid, double radius_cells,
                               bool unknown_blocked) {
  PlannerGrid out;
  out.width = grid.width;
  out.height = grid.height;
  out.origin_x = grid.origin_x;
  out.origin_y = grid.origin_y;
  const size_t n = size_t(std::max(grid.width, 0)) * size_t(std::max(grid.height, 0));
  out.blocked.assign(n, 0);
  const uint8_t occ = static_cast<uint8_t>(CellClass::Occupied);
  const uint8_t unk = static_cast<uint8_t>(CellClass::Unknown);
  const int32_t r = static_cast<int32_t>(std::floor(radius_cells));
  std::vector<std::pair<int32_t, int32_t>> disk;
  for (int32_t dy = -r; dy <= r; ++dy) {
    for (int32_t dx = -r; dx <= r; ++dx) {
      if (double(dx * dx + dy * dy) <= radius_cells * radius_cells) {
        disk.emplace_back(dx, dy);
      }
    }
  }
  for (int32_t y = 0; y < grid.height; ++y) {
    for (int32_t x = 0; x < grid.width; ++x) {
      const uint8_t c = grid.cells[size_t(int64_t(y) * grid.width + x)];
      if (unknown_blocked && c == unk) {
        out.blocked[size_t(int64_t(y) * grid.width + x)] = 1;
      }
      if (c != occ) {
        continue;
      }
      for (const auto& d : disk) {
        const int32_t nx = x + d.first;
        const int32_t ny = y + d.second;
        if (nx >= 0 && ny >= 0 && nx < grid.width && ny < grid.height) {
          out.blocked[size_t(int64_t(ny) * grid.width + nx)] = 1;
        }
      }
    }
  }
  return out;
}

std::optional<std::vector<Cell>> plan_astar(const PlannerGrid& grid, Cell start, Cell goal,
                                            double* path_cost_cells) {
  const int32_t sx = start.x - grid.origin_x;
  const int32_t sy = start.y - grid.origin_y;
  const int32_t gx = goal.x - grid.origin_x;
  const int32_t gy = goal.y - grid.origin_y;
  if (sx < 0 || sy < 0 || sx >= grid.width || sy >= grid.height) {
    return std::nullopt;
  }
  const int64_t s = int64_t(sy) * grid.width + sx;
  if (!free_local(grid, s, gx, gy)) {
    return std::nullopt;
  }
  const size_t n = grid.blocked.size();
  std::vector<double> cost(n, kInf);
  std::vector<int64_t> parent(n, -1);
  std::vector<uint8_t> closed(n, 0);
  using Item = std::pair<double, int64_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  const int64_t t = int64_t(gy) * grid.width + gx;
  cost[size_t(s)] = 0.0;
  open.push({octile(gx - sx, gy - sy), s});
  while (!open.empty()) {
    const int64_t cur = open.top().second;
    open.pop();
    if (closed[size_t(cur)] != 0) {
      continue;
    }
    closed[size_t(cur)] = 1;
    if (cur == t) {
      break;
    }
    const int32_t cx = int32_t(cur % grid.width);
    const int32_t cy = int32_t(cur / grid.width);
    for (const auto& d : kDirs) {
      if (!move_ok(grid, s, cx, cy, d)) {
        continue;
      }
      const int32_t nx = cx + d[0];
      const int32_t ny = cy + d[1];
      const int64_t ni = int64_t(ny) * grid.width + nx;
      const double c = cost[size_t(cur)] + move_cost(d[0], d[1]);
      if (c < cost[size_t(ni)]) {
        cost[size_t(ni)] = c;
        parent[size_t(ni)] = cur;
        open.push({c + octile(gx - nx, gy - ny), ni});
      }
    }
  }
  if (closed[size_t(t)] == 0) {
    return std::nullopt;
  }
  std::vector<Cell> path;
  for (int64_t i = t; i != -1; i = parent[size_t(i)]) {
    path.push_back(
        Cell{grid.origin_x + int32_t(i % grid.width), grid.origin_y + int32_t(i / grid.width)});
  }
  std::reverse(path.begin(), path.end());
  if (path_cost_cells != nullptr) {
    *path_cost_cells = cost[size_t(t)];
  }
  return path;
}

std::vector<double> dijkstra_distances(const PlannerGrid& grid, Cell start) {
  const size_t n = grid.blocked.size();
  std::vector<double> dist(n, kInf);
  const int32_t sx = start.x - grid.origin_x;
  const int32_t sy = start.y - grid.origin_y;
  if (sx < 0 || sy < 0 || sx >= grid.width || sy >= grid.height) {
    return dist;
  }
  using Item = std::pair<double, int64_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  const int64_t s = int64_t(sy) * grid.width + sx;
  dist[size_t(s)] = 0.0;
  open.push({0.0, s});
  while (!open.empty()) {
    const auto [d0, cur] = open.top();
    open.pop();
    if (d0 > dist[size_t(cur)]) {
      continue;
    }
    const int32_t cx = int32_t(cur % grid.width);
    const int32_t cy = int32_t(cur / grid.width);
    for (const auto& d : kDirs) {
      if (!move_ok(grid, s, cx, cy, d)) {
        continue;
      }
      const int64_t ni = int64_t(cy + d[1]) * grid.width + (cx + d[0]);
      const double c = d0 + move_cost(d[0], d[1]);
      if (c < dist[size_t(ni)]) {
        dist[size_t(ni)] = c;
        open.push({c, ni});
      }
    }
  }
  return dist;
}

bool line_of_sight(const PlannerGrid& grid, Cell a, Cell b) {
  // Walk the segment between cell centres with a supercover DDA: every cell it touches.
  int32_t x = a.x;
  int32_t y = a.y;
  const int32_t dx = std::abs(b.x - a.x);
  const int32_t dy = std::abs(b.y - a.y);
  const int32_t sx = b.x > a.x ? 1 : -1;
  const int32_t sy = b.y > a.y ? 1 : -1;
  int32_t ix = 0;
  int32_t iy = 0;
  while (ix < dx || iy < dy) {
    // Compare (0.5 + ix) / dx with (0.5 + iy) / dy without division.
    const int64_t lhs = int64_t(1 + 2 * ix) * dy;
    const int64_t rhs = int64_t(1 + 2 * iy) * dx;
    if (lhs == rhs) {  // through a corner: both side cells count
      if (!grid.free(Cell{x + sx, y}) || !grid.free(Cell{x, y + sy})) {
        return false;
      }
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
    if (!grid.free(Cell{x, y})) {
      return false;
    }
  }
  return true;
}

std::vector<Cell> simplify_path(const PlannerGrid& grid, const std::vector<Cell>& path,
                                std::size_t max_waypoints) {
  std::vector<Cell> out;
  if (path.size() < 2) {
    return out;
  }
  Cell anchor = path.front();
  for (size_t i = 1; i + 1 < path.size(); ++i) {
    if (!line_of_sight(grid, anchor, path[i + 1])) {
      out.push_back(path[i]);
      anchor = path[i];
    }
  }
  out.push_back(path.back());
  if (out.size() > max_waypoints) {
    out.resize(max_waypoints);
  }
  return out;
}

}  // namespace hm::mapping

// Design notes. Diagonal moves need both side cells free so that a path never squeezes between
// two blocked cells touching at a corner (the inflated footprint would overlap both). Octile
// distance is the exact cost on an empty grid under these move costs, hence admissible and
// consistent: A* returns optimal paths, which the tests check against an O(V^2) Dijkstra.
// Inflation marks a disk per occupied cell, O(cells * r^2); for the bridge's maps (a few hundred
// cells a side at 5 cm, radius 2-4 cells) this is small next to the Dijkstra pass.
