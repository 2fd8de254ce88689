/// @file
/// Frontier detection: naive, full and incremental (see frontiers.hpp; the incremental argument
/// is at the end of this file).
#include "hm/bridge/mapping/frontiers.hpp"

#include <algorithm>
#include <queue>
#include <set>

namespace hm::mapping {

namespace {

constexpr uint8_t kFree = static_cast<uint8_t>(CellClass::Free);
constexpr uint8_t kUnknown = static_cast<uint8_t>(CellClass::Unknown);

Frontier make_frontier(std::vector<Cell> cells) {
  std::sort(cells.begin(), cells.end());
  int64_t sx = 0;
  int64_t sy = 0;
  for (const Cell& c : cells) {
    sx += c.x;
    sy += c.y;
  }
  Frontier f;
  const double n = double(cells.size());
  f.centroid_x_cells = double(sx) / n;
  f.centroid_y_cells = double(sy) / n;
  f.cells = std::move(cells);
  return f;
}

void sort_frontiers(std::vector<Frontier>& fs) {
  std::sort(fs.begin(), fs.end(),
            [](const Frontier& a, const Frontier& b) { return a.cells.front() < b.cells.front(); });
}

// Frontier test on flat storage; outside cells are Unknown.
inline bool is_frontier_local(const uint8_t* g, int32_t w, int32_t h, int32_t x, int32_t y) {
  const int64_t i = int64_t(y) * w + x;
  if (g[i] != kFree) {
    return false;
  }
  return x == 0 || y == 0 || x == w - 1 || y == h - 1 || g[i - 1] == kUnknown ||
         g[i + 1] == kUnknown || g[i - w] == kUnknown || g[i + w] == kUnknown;
}

}  // namespace

bool operator==(const Frontier& a, const Frontier& b) {
  return a.cells == b.cells;
}

std::vector<Frontier> detect_frontiers_naive(const ClassGridView& grid) {
  std::set<std::pair<int32_t, int32_t>> frontier;  // (y, x) global
  for (int32_t y = grid.origin_y; y < grid.origin_y + grid.height; ++y) {
    for (int32_t x = grid.origin_x; x < grid.origin_x + grid.width; ++x) {
      if (grid.at(Cell{x, y}) != CellClass::Free) {
        continue;
      }
      const Cell n4[4] = {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}};
      for (const Cell& n : n4) {
        if (grid.at(n) == CellClass::Unknown) {
          frontier.insert({y, x});
          break;
        }
      }
    }
  }
  std::vector<Frontier> out;
  std::set<std::pair<int32_t, int32_t>> done;
  for (const auto& start : frontier) {
    if (done.count(start) != 0) {
      continue;
    }
    std::vector<Cell> cells;
    std::queue<std::pair<int32_t, int32_t>> q;
    q.push(start);
    done.insert(start);
    while (!q.empty()) {
      const auto cur = q.front();
      q.pop();
      cells.push_back(Cell{cur.second, cur.first});
      for (int32_t dy = -1; dy <= 1; ++dy) {
        for (int32_t dx = -1; dx <= 1; ++dx) {
          const std::pair<int32_t, int32_t> n{cur.first + dy, cur.second + dx};
          if (frontier.count(n) != 0 && done.count(n) == 0) {
            done.insert(n);
            q.push(n);
          }
        }
      }
    }
    out.push_back(make_frontier(std::move(cells)));
  }
  sort_frontiers(out);
  return out;
}

std::vector<Frontier> detect_frontiers_full(const ClassGridView& grid) {
  const int32_t w = grid.width;
  const int32_t h = grid.height;
  std::vector<Frontier> out;
  if (w <= 0 || h <= 0) {
    return out;
  }
  const uint8_t* g = grid.cells;
  std::vector<uint8_t> mark(size_t(w) * size_t(h), 0);  // 1 = frontier, 2 = grouped
  for (int32_t y = 0; y < h; ++y) {
    const int64_t row = int64_t(y) * w;
    for (int32_t x = 0; x < w; ++x) {
      if (g[row + x] == kFree && is_frontier_local(g, w, h, x, y)) {
        mark[size_t(row + x)] = 1;
      }
    }
  }
  std::vector<int64_t> stack;
  for (int64_t i = 0; i < int64_t(w) * h; ++i) {
    if (mark[size_t(i)] != 1) {
      continue;
    }
    std::vector<Cell> cells;
    mark[size_t(i)] = 2;
    stack.push_back(i);
    while (!stack.empty()) {
      const int64_t cur = stack.back();
      stack.pop_back();
      const int32_t cx = int32_t(cur % w);
      const int32_t cy = int32_t(cur / w);
      cells.push_back(Cell{grid.origin_x + cx, grid.origin_y + cy});
      for (int32_t dy = -1; dy <= 1; ++dy) {
        const int32_t ny = cy + dy;
        if (ny < 0 || ny >= h) {
          continue;
        }
        for (int32_t dx = -1; dx <= 1; ++dx) {
          const int32_t nx = cx + dx;
          if (nx < 0 || nx >= w) {
            continue;
          }
          const int64_t n = int64_t(ny) * w + nx;
          if (mark[size_t(n)] == 1) {
            mark[size_t(n)] = 2;
            stack.push_back(n);
          }
        }
      }
    }
    out.push_back(make_frontier(std::move(cells)));
  }
  return out;  // row-major discovery order = sorted by first cell
}

bool IncrementalFrontiers::frontier_at(int32_t lx, int32_t ly) const {
  return is_frontier_local(grid_.cells, grid_.width, grid_.height, lx, ly);
}

int32_t IncrementalFrontiers::new_label() {
  ++live_count_;
  if (!free_labels_.empty()) {
    const int32_t l = free_labels_.back();
    free_labels_.pop_back();
    return l;
  }
  comps_.emplace_back();
  comp_mark_.push_back(0);
  return int32_t(comps_.size() - 1);
}

void IncrementalFrontiers::grow_component(int64_t seed, std::vector<int64_t>& stack) {
  const int32_t w = grid_.width;
  const int32_t h = grid_.height;
  const int32_t l = new_label();
  std::vector<int64_t>& cells = comps_[size_t(l)];
  label_[size_t(seed)] = l;
  stack.push_back(seed);
  while (!stack.empty()) {
    const int64_t cur = stack.back();
    stack.pop_back();
    cells.push_back(cur);
    const int32_t cx = int32_t(cur % w);
    const int32_t cy = int32_t(cur / w);
    for (int32_t dy = -1; dy <= 1; ++dy) {
      const int32_t ny = cy + dy;
      if (ny < 0 || ny >= h) {
        continue;
      }
      for (int32_t dx = -1; dx <= 1; ++dx) {
        const int32_t nx = cx + dx;
        if (nx < 0 || nx >= w) {
          continue;
        }
        const int64_t n = int64_t(ny) * w + nx;
        if (flag_[size_t(n)] != 0 && label_[size_t(n)] == 0) {
          label_[size_t(n)] = l;
          stack.push_back(n);
        }
      }
    }
  }
}

void IncrementalFrontiers::rebuild(const ClassGridView& grid) {
  grid_ = grid;
  const size_t n = size_t(std::max(grid.width, 0)) * size_t(std::max(grid.height, 0));
  flag_.assign(n, 0);
  label_.assign(n, 0);
  comps_.assign(1, {});
  comp_mark_.assign(1, 0);
  free_labels_.clear();
  cell_count_ = 0;
  live_count_ = 0;
  for (int32_t y = 0; y < grid.height; ++y) {
    for (int32_t x = 0; x < grid.width; ++x) {
      if (frontier_at(x, y)) {
        flag_[size_t(int64_t(y) * grid.width + x)] = 1;
        ++cell_count_;
      }
    }
  }
  std::vector<int64_t> stack;
  for (size_t i = 0; i < n; ++i) {
    if (flag_[i] != 0 && label_[i] == 0) {
      grow_component(int64_t(i), stack);
    }
  }
}

void IncrementalFrontiers::update(const ClassGridView& grid, const std::vector<Cell>& changed) {
  if (grid.width != grid_.width || grid.height != grid_.height || grid.origin_x != grid_.origin_x ||
      grid.origin_y != grid_.origin_y || flag_.empty()) {
    rebuild(grid);
    return;
  }
  grid_ = grid;
  const int32_t w = grid.width;
  const int32_t h = grid.height;
  // 1. Components with a frontier cell within Chebyshev distance 2 of a change are dissolved.
  std::vector<int32_t> affected;
  for (const Cell& c : changed) {
    const int32_t cx = c.x - grid.origin_x;
    const int32_t cy = c.y - grid.origin_y;
    if (cx < 0 || cy < 0 || cx >= w || cy >= h) {
      continue;
    }
    for (int32_t y = std::max(cy - 2, 0); y <= std::min(cy + 2, h - 1); ++y) {
      for (int32_t x = std::max(cx - 2, 0); x <= std::min(cx + 2, w - 1); ++x) {
        const int32_t l = label_[size_t(int64_t(y) * w + x)];
        if (l != 0 && comp_mark_[size_t(l)] == 0) {
          comp_mark_[size_t(l)] = 1;
          affected.push_back(l);
        }
      }
    }
  }
  std::vector<int64_t> seeds;
  for (const int32_t l : affected) {
    for (const int64_t i : comps_[size_t(l)]) {
      label_[size_t(i)] = 0;
      seeds.push_back(i);
    }
    comps_[size_t(l)].clear();
    comp_mark_[size_t(l)] = 0;
    free_labels_.push_back(l);
    --live_count_;
  }
  // 2. Frontier flags of each changed cell and its 4-neighbours.
  for (const Cell& c : changed) {
    const int32_t cx = c.x - grid.origin_x;
    const int32_t cy = c.y - grid.origin_y;
    if (cx < 0 || cy < 0 || cx >= w || cy >= h) {
      continue;
    }
    const int32_t nbr[5][2] = {{0, 0}, {1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (const auto& d : nbr) {
      const int32_t x = cx + d[0];
      const int32_t y = cy + d[1];
      if (x < 0 || y < 0 || x >= w || y >= h) {
        continue;
      }
      const int64_t i = int64_t(y) * w + x;
      const uint8_t f = frontier_at(x, y) ? 1 : 0;
      if (f != flag_[size_t(i)]) {
        flag_[size_t(i)] = f;
        if (f != 0) {
          ++cell_count_;
          seeds.push_back(i);
        } else {
          --cell_count_;
        }
      }
    }
  }
  // 3. Regroup the seeds (cells of dissolved components that are still frontier, new cells).
  std::vector<int64_t> stack;
  for (const int64_t i : seeds) {
    if (flag_[size_t(i)] != 0 && label_[size_t(i)] == 0) {
      grow_component(i, stack);
    }
  }
}

std::vector<Frontier> IncrementalFrontiers::frontiers() const {
  std::vector<Frontier> out;
  out.reserve(live_count_);
  for (size_t l = 1; l < comps_.size(); ++l) {
    if (comps_[l].empty()) {
      continue;
    }
    std::vector<Cell> cells;
    cells.reserve(comps_[l].size());
    for (const int64_t i : comps_[l]) {
      cells.push_back(Cell{grid_.origin_x + int32_t(i % grid_.width),
                           grid_.origin_y + int32_t(i / grid_.width)});
    }
    out.push_back(make_frontier(std::move(cells)));
  }
  sort_frontiers(out);
  return out;
}

bool IncrementalFrontiers::is_frontier(Cell c) const {
  if (!grid_.contains(c) || flag_.empty()) {
    return false;
  }
  return flag_[size_t(grid_.index_of(c))] != 0;
}

}  // namespace hm::mapping

// Why the incremental update is exact. Whether a cell is a frontier cell depends only on its own
// class and its 4-neighbours' classes, so a class change at c can flip the flag of c and its four
// neighbours only (step 2 recomputes exactly those). Components can change only where a flag
// flipped: a removed frontier cell may split its component, a new one may merge components it is
// 8-adjacent to. Every flipped cell lies within distance 1 of c and its 8-neighbours within
// distance 2, so every component that can split or merge has a cell within Chebyshev distance 2
// of c and is dissolved in step 1. Components not dissolved keep their cells and stay maximal: a
// new adjacency to them would need a flipped cell within distance 1 of one of their cells, i.e. a
// cell of theirs within distance 2 of c. Step 3 regroups every frontier cell left without a label
// (cells of dissolved components that are still frontier cells, plus new ones); the flood fill
// only walks unlabelled cells, which by the argument above can only belong to dissolved
// components, so the result equals a full labelling.
