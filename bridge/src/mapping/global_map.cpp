/// @file
/// GlobalMap: growing dense storage, strip assembly, classification (sonar integration is in
/// global_map_sonar.cpp).
#include "hm/bridge/mapping/global_map.hpp"

#include <algorithm>
#include <cmath>

namespace hm::mapping {

namespace {

int32_t floor_div(int32_t a, int32_t b) {
  int32_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) {
    --q;
  }
  return q;
}

}  // namespace

GlobalMap::GlobalMap(const MapConfig& cfg)
    : cfg_(cfg),
      occ_logodds_(logit(cfg_.occupied_prob)),
      free_logodds_(logit(cfg_.free_prob)),
      free_stop_logodds_(logit(cfg_.sonar.free_stop_prob)),
      grazing_cos2_(-std::cos(2.0 * cfg_.sonar.critical_incidence_rad)) {}

Cell GlobalMap::cell_of(double x_m, double y_m) const {
  return Cell{static_cast<int32_t>(std::floor(x_m / cfg_.resolution_m)),
              static_cast<int32_t>(std::floor(y_m / cfg_.resolution_m))};
}

Point2 GlobalMap::centre_of(Cell c) const {
  return Point2{(c.x + 0.5) * cfg_.resolution_m, (c.y + 0.5) * cfg_.resolution_m};
}

void GlobalMap::ensure_contains(Cell lo, Cell hi) {
  if (width_ > 0 && inside(lo) && inside(hi)) {
    return;
  }
  int32_t x0 = lo.x;
  int32_t y0 = lo.y;
  int32_t x1 = hi.x;
  int32_t y1 = hi.y;
  if (width_ > 0) {
    x0 = std::min(x0, origin_x_);
    y0 = std::min(y0, origin_y_);
    x1 = std::max(x1, origin_x_ + width_ - 1);
    y1 = std::max(y1, origin_y_ + height_ - 1);
  }
  const int32_t k = cfg_.chunk_cells;
  x0 = floor_div(x0, k) * k;
  y0 = floor_div(y0, k) * k;
  x1 = (floor_div(x1, k) + 1) * k;  // exclusive
  y1 = (floor_div(y1, k) + 1) * k;
  const int32_t w = x1 - x0;
  const int32_t h = y1 - y0;
  const size_t n = size_t(w) * size_t(h);
  std::vector<uint8_t> counts(n, 0);
  std::vector<float> logodds(n, 0.0f);
  std::vector<uint8_t> classes(n, static_cast<uint8_t>(CellClass::Unknown));
  std::vector<uint8_t> seen(n, 0);
  for (int32_t ly = 0; ly < height_; ++ly) {
    const size_t src = size_t(ly) * size_t(width_);
    const size_t dst = size_t(ly + origin_y_ - y0) * size_t(w) + size_t(origin_x_ - x0);
    std::copy_n(counts_.begin() + int64_t(src), width_, counts.begin() + int64_t(dst));
    std::copy_n(logodds_.begin() + int64_t(src), width_, logodds.begin() + int64_t(dst));
    std::copy_n(classes_.begin() + int64_t(src), width_, classes.begin() + int64_t(dst));
    std::copy_n(seen_.begin() + int64_t(src), width_, seen.begin() + int64_t(dst));
  }
  counts_.swap(counts);
  logodds_.swap(logodds);
  classes_.swap(classes);
  seen_.swap(seen);
  origin_x_ = x0;
  origin_y_ = y0;
  width_ = w;
  height_ = h;
  ++geometry_version_;
}

bool GlobalMap::observed_bounds(Cell& lo, Cell& hi) const {
  bool any = false;
  for (int32_t ly = 0; ly < height_; ++ly) {
    for (int32_t lx = 0; lx < width_; ++lx) {
      const size_t i = size_t(ly) * size_t(width_) + size_t(lx);
      if (counts_[i] == 0 && seen_[i] == 0) {
        continue;
      }
      const Cell c{origin_x_ + lx, origin_y_ + ly};
      if (!any) {
        lo = c;
        hi = c;
        any = true;
      } else {
        lo.x = std::min(lo.x, c.x);
        lo.y = std::min(lo.y, c.y);
        hi.x = std::max(hi.x, c.x);
        hi.y = std::max(hi.y, c.y);
      }
    }
  }
  return any;
}

void GlobalMap::set_count_code(Cell c, uint8_t code) {
  ensure_contains(c, c);
  counts_[size_t(local_index(c))] = std::min<uint8_t>(code, 15);
}

uint8_t GlobalMap::count_code(Cell c) const {
  return inside(c) ? counts_[size_t(local_index(c))] : 0;
}

void GlobalMap::apply_strip(const CountStrip& strip) {
  if (strip.codes.empty()) {
    return;
  }
  const int32_t n = static_cast<int32_t>(strip.codes.size());
  const Cell first{strip.x0, strip.y0};
  const Cell last = strip.axis == proto::StripAxis::Row ? Cell{strip.x0 + n - 1, strip.y0}
                                                        : Cell{strip.x0, strip.y0 + n - 1};
  ensure_contains(first, last);
  for (int32_t i = 0; i < n; ++i) {
    const uint8_t code = strip.codes[size_t(i)];
    if (code == 0) {
      continue;
    }
    const Cell c = strip.axis == proto::StripAxis::Row ? Cell{strip.x0 + i, strip.y0}
                                                       : Cell{strip.x0, strip.y0 + i};
    counts_[size_t(local_index(c))] = std::min<uint8_t>(code, 15);
  }
}

CellClass GlobalMap::class_of_count_code(uint8_t code) const {
  if (code == 0) {
    return CellClass::Unknown;
  }
  const int32_t count = int32_t(code) - 1;
  if (count >= cfg_.counts_occupied) {
    return CellClass::Occupied;
  }
  return count < cfg_.counts_free_below ? CellClass::Free : CellClass::Unknown;
}

ClassGridView GlobalMap::counts_class_view(std::vector<uint8_t>& storage) const {
  storage.resize(counts_.size());
  std::transform(counts_.begin(), counts_.end(), storage.begin(),
                 [this](uint8_t code) { return static_cast<uint8_t>(class_of_count_code(code)); });
  return ClassGridView{storage.data(), width_, height_, origin_x_, origin_y_};
}

void GlobalMap::set_logodds_local(int64_t i, Cell c, double value) {
  const double v = std::clamp(value, cfg_.logodds_min, cfg_.logodds_max);
  logodds_[size_t(i)] = static_cast<float>(v);
  seen_[size_t(i)] = 1;
  const double stored = double(logodds_[size_t(i)]);
  CellClass cls = CellClass::Unknown;
  if (stored >= occ_logodds_) {
    cls = CellClass::Occupied;
  } else if (stored <= free_logodds_) {
    cls = CellClass::Free;
  }
  const uint8_t b = static_cast<uint8_t>(cls);
  if (classes_[size_t(i)] != b) {
    classes_[size_t(i)] = b;
    if (changes_overflowed_) {
      return;
    }
    if (changes_.size() >= std::max<size_t>(4096, classes_.size())) {
      changes_overflowed_ = true;
      changes_.clear();
      return;
    }
    changes_.push_back(c);
  }
}

void GlobalMap::clear_logodds() {
  std::fill(logodds_.begin(), logodds_.end(), 0.0f);
  std::fill(classes_.begin(), classes_.end(), static_cast<uint8_t>(CellClass::Unknown));
  std::fill(seen_.begin(), seen_.end(), uint8_t{0});
  changes_.clear();
  changes_overflowed_ = true;
  kept_.clear();  // the readings integrated next are kept again
}

void GlobalMap::add_logodds(Cell c, double delta) {
  ensure_contains(c, c);
  const int64_t i = local_index(c);
  set_logodds_local(i, c, double(logodds_[size_t(i)]) + delta);
}

double GlobalMap::logodds(Cell c) const {
  return inside(c) ? double(logodds_[size_t(local_index(c))]) : 0.0;
}

bool GlobalMap::logodds_seen(Cell c) const {
  return inside(c) && seen_[size_t(local_index(c))] != 0;
}

CellClass GlobalMap::cell_class(Cell c) const {
  return inside(c) ? static_cast<CellClass>(classes_[size_t(local_index(c))]) : CellClass::Unknown;
}

ClassGridView GlobalMap::class_view() const {
  return ClassGridView{classes_.data(), width_, height_, origin_x_, origin_y_};
}

std::vector<Cell> GlobalMap::take_class_changes(bool* overflowed) {
  if (overflowed != nullptr) {
    *overflowed = changes_overflowed_;
  }
  changes_overflowed_ = false;
  std::vector<Cell> out;
  out.swap(changes_);
  return out;
}

}  // namespace hm::mapping
