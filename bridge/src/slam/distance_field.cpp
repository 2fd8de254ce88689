/// @file
/// DistanceField: seeds from the log-odds layer, two 1-D squared-distance passes (rationale at
/// the end).
#include "hm/bridge/slam/distance_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hm::slam {
namespace {

constexpr double kBig =
    1e12;  // "no seed": finite, so the envelope arithmetic never meets inf - inf

/// Lower envelope of parabolas: d[q] = min_p (q - p)^2 + f[p], arg[q] = the minimising p.
/// f must be finite (no seed: kBig), so every intersection s is finite and exceeds z[0].
void transform_1d(const double* f, int32_t n, double* d, int32_t* arg, int32_t* v, double* z) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  int32_t k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  for (int32_t q = 1; q < n; ++q) {
    double s = 0.0;
    while (true) {
      const int32_t p = v[k];
      s = ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * (q - p));
      if (s > z[k]) break;
      --k;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (int32_t q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const int32_t p = v[k];
    d[q] = double(q - p) * (q - p) + f[p];
    arg[q] = p;
  }
}

int32_t floor_cell(double v_m, double res_m) {
  return static_cast<int32_t>(std::floor(v_m / res_m));
}

}  // namespace

size_t DistanceField::build(const mapping::GlobalMap& map, double min_x_m, double min_y_m,
                            double max_x_m, double max_y_m, int32_t subdiv, double occupied_logodds,
                            double max_dist_m) {
  subdiv_ = std::clamp(subdiv, int32_t{1}, int32_t{4});
  const double map_res = map.resolution_m();
  res_m_ = map_res / subdiv_;
  cell_x0_ = floor_cell(min_x_m, map_res);
  cell_y0_ = floor_cell(min_y_m, map_res);
  const int32_t cx1 = std::max(cell_x0_, floor_cell(max_x_m, map_res));
  const int32_t cy1 = std::max(cell_y0_, floor_cell(max_y_m, map_res));
  width_ = (cx1 - cell_x0_ + 1) * subdiv_;
  height_ = (cy1 - cell_y0_ + 1) * subdiv_;
  origin_x_m_ = cell_x0_ * map_res;
  origin_y_m_ = cell_y0_ * map_res;
  max_cells_ = static_cast<uint8_t>(std::clamp(std::lround(max_dist_m / res_m_), 1L, 254L));
  const size_t n = size_t(width_) * size_t(height_);
  std::vector<double> sq(n, kBig);
  size_t occupied = 0;
  for (int32_t cy = cell_y0_; cy <= cy1; ++cy) {
    for (int32_t cx = cell_x0_; cx <= cx1; ++cx) {
      if (map.logodds(mapping::Cell{cx, cy}) < occupied_logodds) continue;
      ++occupied;
      const int32_t fx = (cx - cell_x0_) * subdiv_;
      const int32_t fy = (cy - cell_y0_) * subdiv_;
      for (int32_t j = 0; j < subdiv_; ++j) {
        for (int32_t i = 0; i < subdiv_; ++i)
          sq[size_t(fy + j) * size_t(width_) + size_t(fx + i)] = 0.0;
      }
    }
  }
  const int32_t longest = std::max(width_, height_);
  f_.resize(size_t(longest));
  d_.resize(size_t(longest));
  z_.resize(size_t(longest) + 1);
  v_.resize(size_t(longest));
  arg_.resize(size_t(longest));
  col_arg_.assign(n, 0);
  // Pass 1: along each column (y), squared distance to the nearest seed of that column.
  for (int32_t x = 0; x < width_; ++x) {
    for (int32_t y = 0; y < height_; ++y)
      f_[size_t(y)] = sq[size_t(y) * size_t(width_) + size_t(x)];
    transform_1d(f_.data(), height_, d_.data(), arg_.data(), v_.data(), z_.data());
    for (int32_t y = 0; y < height_; ++y) {
      const size_t i = size_t(y) * size_t(width_) + size_t(x);
      sq[i] = d_[size_t(y)];
      col_arg_[i] = arg_[size_t(y)];
    }
  }
  // Pass 2: along each row (x) over the column results.
  dist_.assign(n, kFar);
  nearest_.assign(n, -1);
  const double max_sq = double(max_cells_) * max_cells_;
  for (int32_t y = 0; y < height_; ++y) {
    const size_t row = size_t(y) * size_t(width_);
    transform_1d(&sq[row], width_, d_.data(), arg_.data(), v_.data(), z_.data());
    for (int32_t x = 0; x < width_; ++x) {
      const double dsq = d_[size_t(x)];
      if (dsq > max_sq) continue;
      const int32_t sx = arg_[size_t(x)];
      dist_[row + size_t(x)] = static_cast<uint8_t>(std::lround(std::sqrt(dsq)));
      nearest_[row + size_t(x)] = col_arg_[row + size_t(sx)] * width_ + sx;
    }
  }
  return occupied;
}

int64_t DistanceField::index_of(double x_m, double y_m) const {
  const double u = (x_m - origin_x_m_) / res_m_;
  const double v = (y_m - origin_y_m_) / res_m_;
  if (!(u >= 0.0 && v >= 0.0 && u < width_ && v < height_)) return -1;
  return int64_t(v) * width_ + int64_t(u);
}

double DistanceField::distance_m(double x_m, double y_m, double* dx, double* dy) const {
  const double far = double(max_cells_) * res_m_;
  if (dx != nullptr) *dx = 0.0;
  if (dy != nullptr) *dy = 0.0;
  const double u = (x_m - origin_x_m_) / res_m_ - 0.5;
  const double v = (y_m - origin_y_m_) / res_m_ - 0.5;
  if (!(u >= 0.0 && v >= 0.0 && u < width_ - 1 && v < height_ - 1)) return far;
  const int32_t i = static_cast<int32_t>(u);
  const int32_t j = static_cast<int32_t>(v);
  const double a = u - i;
  const double b = v - j;
  auto at = [&](int32_t x, int32_t y) {
    const uint8_t c = dist_[size_t(y) * size_t(width_) + size_t(x)];
    return c == kFar ? double(max_cells_) : double(c);
  };
  const double d00 = at(i, j), d10 = at(i + 1, j), d01 = at(i, j + 1), d11 = at(i + 1, j + 1);
  const double d = (1 - b) * ((1 - a) * d00 + a * d10) + b * ((1 - a) * d01 + a * d11);
  if (dx != nullptr) *dx = (1 - b) * (d10 - d00) + b * (d11 - d01);
  if (dy != nullptr) *dy = (1 - a) * (d01 - d00) + a * (d11 - d10);
  return d * res_m_;
}

mapping::Cell DistanceField::nearest_cell(int64_t i) const {
  const int32_t s = nearest_[size_t(i)];
  if (s < 0) return mapping::Cell{cell_x0_, cell_y0_};
  return mapping::Cell{cell_x0_ + (s % width_) / subdiv_, cell_y0_ + (s / width_) / subdiv_};
}

}  // namespace hm::slam

// Rationale
// - A map cell with occupied evidence means "a surface lies somewhere in this cell", so all of
//   its field cells are at distance 0 and the field measures the distance to the cell's square,
//   not to its centre. The finer field (subdiv 2: 2.5 cm for 5 cm cells) lets the correlative
//   search step by half a map cell with one byte read per point.
// - Exact transform: the two passes (columns, then rows over the column results) of Felzenszwalb
//   and Huttenlocher, "Distance Transforms of Sampled Functions", Theory of Computing 8 (2012),
//   carrying the minimising index so the nearest occupied cell (and so the keyframe that put it
//   there) is known for every point.
// - Distances are stored in whole field cells in one byte: the search compares them against the
//   range noise (several centimetres), so rounding to a field cell costs nothing and keeps the
//   field small enough for the cache.
