/// @file
/// GlobalMap::integrate_sonar: one reading against the current map (model in sonar_model.hpp,
/// rationale at the end of this file).
#include <algorithm>
#include <cmath>
#include <limits>

#include "hm/bridge/mapping/global_map.hpp"

namespace hm::mapping {

namespace {

using geo::kPi;
constexpr float kNoBlock = std::numeric_limits<float>::max();
constexpr double kRingSigmas = 3.0;  // the soft range window spans +-3 standard deviations
constexpr double kMinWeight = 0.01;  // cells with a smaller free or arc probability are skipped

}  // namespace

void GlobalMap::clip_row(const Beam& b, double dx0, double dy, double half, int32_t& k0,
                         int32_t& k1) const {
  // Along the row, x = x0 + k res: along = a0 + k res c and across = b0 - k res s are linear, so
  // each of along >= 0 and |across| <= along tan(beta) + half (a superset of the cone and its
  // half-cell axis band) keeps an interval of k.
  const double res = cfg_.resolution_m;
  const double a0 = dx0 * b.c + dy * b.s;
  const double b0 = -dx0 * b.s + dy * b.c;
  // alpha + beta k <= 0 for each constraint.
  const double alpha[3] = {-a0, b0 - b.tan_beta * a0 - half, -b0 - b.tan_beta * a0 - half};
  const double beta[3] = {-res * b.c, -res * (b.s + b.tan_beta * b.c),
                          res * (b.s - b.tan_beta * b.c)};
  double lo = double(k0);
  double hi = double(k1);
  for (int j = 0; j < 3; ++j) {
    if (beta[j] > 1e-12) {
      hi = std::min(hi, std::floor(-alpha[j] / beta[j]) + 1.0);
    } else if (beta[j] < -1e-12) {
      lo = std::max(lo, std::ceil(-alpha[j] / beta[j]) - 1.0);
    } else if (alpha[j] > 0.0) {
      hi = lo - 1.0;
    }
  }
  // Clamp in double before converting: near an axis-parallel beam a bound can be far outside
  // int32 (converting it would be undefined behaviour).
  lo = std::max(lo, double(k0));
  hi = std::min(hi, double(k1));
  if (hi < lo) {
    k1 = k0 - 1;  // empty row
    return;
  }
  k0 = static_cast<int32_t>(lo);
  k1 = static_cast<int32_t>(hi);
}

GlobalMap::Incidence GlobalMap::wall_incidence(Cell c, double ux, double uy,
                                               const float* logodds) const {
  double sw = 0.0;
  double sx = 0.0;
  double sy = 0.0;
  double sxx = 0.0;
  double syy = 0.0;
  double sxy = 0.0;
  int n = 0;
  const bool whole = inside(Cell{c.x - 2, c.y - 2}) && inside(Cell{c.x + 2, c.y + 2});
  const int64_t centre = local_index(c);
  for (int32_t dy = -2; dy <= 2; ++dy) {
    for (int32_t dx = -2; dx <= 2; ++dx) {
      if (!whole && !inside(Cell{c.x + dx, c.y + dy})) {
        continue;
      }
      const double l = double(logodds[size_t(centre + int64_t(dy) * width_ + dx)]);
      if (l <= 0.0) {
        continue;
      }
      ++n;
      sw += l;
      sx += l * dx;
      sy += l * dy;
      sxx += l * dx * dx;
      syy += l * dy * dy;
      sxy += l * dx * dy;
    }
  }
  if (n < 3) {
    return Incidence::NoWall;
  }
  const double mx = sx / sw;
  const double my = sy / sw;
  const double cxx = sxx / sw - mx * mx;
  const double cyy = syy / sw - my * my;
  const double cxy = sxy / sw - mx * my;
  const double a = cxx - cyy;
  const double b = 2.0 * cxy;
  const double mag = std::sqrt(a * a + b * b);
  if (mag <= 0.0 || mag < cfg_.sonar.wall_anisotropy_min * (cxx + cyy)) {
    return Incidence::NoWall;
  }
  // (a, b) / mag is (cos, sin) of twice the wall's direction; (ux^2 - uy^2, 2 ux uy) of twice the
  // ray's. Their dot product is cos(2 * angle between ray and wall).
  const double cos2 = (a * (ux * ux - uy * uy) + b * 2.0 * ux * uy) / mag;
  return cos2 > grazing_cos2_ ? Incidence::Grazing : Incidence::Facing;
}

void GlobalMap::cover_sector(const SonarReading& reading, double extent_m, Cell& lo, Cell& hi) {
  // Apex, arc ends, and any axis-aligned extreme inside the arc.
  const double beta = reading.half_angle_rad;
  double min_x = reading.x_m;
  double max_x = reading.x_m;
  double min_y = reading.y_m;
  double max_y = reading.y_m;
  auto include_dir = [&](double a) {
    const double x = reading.x_m + extent_m * std::cos(a);
    const double y = reading.y_m + extent_m * std::sin(a);
    min_x = std::min(min_x, x);
    max_x = std::max(max_x, x);
    min_y = std::min(min_y, y);
    max_y = std::max(max_y, y);
  };
  include_dir(reading.theta_rad - beta);
  include_dir(reading.theta_rad + beta);
  for (int q = 0; q < 4; ++q) {
    const double a = q * 0.5 * kPi;
    if (std::fabs(geo::wrap_rad(a - reading.theta_rad)) <= beta) {
      include_dir(a);
    }
  }
  const double res = cfg_.resolution_m;
  lo = cell_of(min_x - res, min_y - res);
  hi = cell_of(max_x + res, max_y + res);
  ensure_contains(lo, hi);
}

void GlobalMap::rerender_knowing_walls() {
  if (kept_.empty()) return;
  prior_logodds_ = logodds_;
  const std::vector<SonarReading> readings = std::move(kept_);
  kept_.clear();
  const uint64_t version = geometry_version_;
  const uint64_t counted = sonar_readings_;
  clear_logodds();
  for (const SonarReading& r : readings) {
    if (geometry_version_ != version) break;  // cannot happen: every reading fitted before
    integrate_sonar(r);
  }
  sonar_readings_ = counted;
  prior_logodds_.clear();
  prior_logodds_.shrink_to_fit();
}

void GlobalMap::integrate_sonar(const SonarReading& reading) {
  if (keep_readings_) kept_.push_back(reading);
  const SonarModelParams& p = cfg_.sonar;
  const double res = cfg_.resolution_m;
  const double beta = reading.half_angle_rad;
  if (!(beta > 0.0 && beta < 0.5 * kPi)) {
    return;
  }
  if (reading.echo && reading.range_m < p.min_range_m) {
    return;
  }
  ++sonar_readings_;
  if (!sonar_table_ || sonar_table_->half_angle_rad() != beta) {
    sonar_table_.emplace(p, beta, 0.5 * res);
  }
  if (!reading.echo || reading.range_m > p.max_range_m) {
    integrate_no_echo(reading, std::min(p.free_limit_m, p.max_range_m));
    return;
  }
  Beam b{};
  b.x_m = reading.x_m;
  b.y_m = reading.y_m;
  b.c = std::cos(reading.theta_rad);
  b.s = std::sin(reading.theta_rad);
  b.range_m = reading.range_m;
  b.half_depth_m = 0.5 * res * (std::fabs(b.c) + std::fabs(b.s));
  b.sigma_m = std::max(p.range_sigma_min_m, p.range_sigma_frac * reading.range_m);
  b.ring_m = b.half_depth_m + kRingSigmas * b.sigma_m;
  b.tan_beta = std::tan(beta);
  b.tan_free = std::tan(p.free_cone_fraction * beta);
  b.bin_scale = kSonarBins / (2.0 * b.tan_beta);
  Cell lo;
  Cell hi;
  cover_sector(reading, b.range_m + b.ring_m, lo, hi);
  collect_cone(b, lo, hi);
  score_arc(b);
  apply_cone();
}

void GlobalMap::collect_cone(const Beam& b, Cell lo, Cell hi) {
  const SonarTable& table = *sonar_table_;
  const double res = cfg_.resolution_m;
  const double half = 0.5 * res;
  const double end_m = b.range_m + b.ring_m;
  auto bin_of = [&](double ts) {
    return std::clamp(static_cast<int32_t>((ts + b.tan_beta) * b.bin_scale), 0, kSonarBins - 1);
  };
  block_m_.assign(size_t(kSonarBins), kNoBlock);
  free_cells_.clear();
  arc_cells_.clear();
  for (int32_t y = lo.y; y <= hi.y; ++y) {
    const double dy = (y + 0.5) * res - b.y_m;
    const double dx0 = (lo.x + 0.5) * res - b.x_m;
    int32_t k0 = 0;
    int32_t k1 = hi.x - lo.x;
    clip_row(b, dx0, dy, half, k0, k1);
    double along = (dx0 + k0 * res) * b.c + dy * b.s;
    double across = -(dx0 + k0 * res) * b.s + dy * b.c;
    for (int32_t x = lo.x + k0; x <= lo.x + k1; ++x, along += res * b.c, across -= res * b.s) {
      if (along < 0.0) {
        continue;
      }
      const double ts = along > 0.0 ? across / along : 0.0;
      double tan_off = std::fabs(ts);
      if (tan_off > b.tan_beta) {
        if (std::fabs(across) > half) {
          continue;
        }
        tan_off = b.tan_beta;  // within half a cell of the axis: inside, at the cone's edge
      }
      const double r2 = along * along + across * across;
      if (r2 > end_m * end_m) {
        continue;
      }
      const double r = std::sqrt(r2);
      // z: how far the measured range lies beyond the cell's centre. An occupied cell's echo
      // comes from its near face, half_depth before the centre.
      const double z = b.range_m - r;
      double before = 1.0;
      double on_arc = 0.0;
      if (z < b.ring_m) {
        on_arc = table.normal_peak((z + b.half_depth_m) / b.sigma_m);
        before = table.normal_cdf((z - b.half_depth_m) / b.sigma_m) * (1.0 - on_arc);
      }
      const Cell cell{x, y};
      const int64_t i = local_index(cell);
      ConeCell k{i,
                 cell,
                 static_cast<float>(r),
                 static_cast<float>(tan_off),
                 bin_of(ts),
                 static_cast<float>(before),
                 static_cast<float>(on_arc),
                 0.0f,
                 0.0f,
                 static_cast<uint8_t>(Incidence::NoWall)};
      const double l = double(logodds_[size_t(i)]);
      const bool wall = prior_wall(i);
      if ((l > 0.0 || wall) && r > 0.0) {
        // Known obstacles and grazed walls block the bins their footprint (a circle of half a
        // cell's diagonal) covers. A grazed wall gets nothing itself; a known obstacle met
        // nearer to the normal still takes this reading's evidence but shields what lies behind.
        // During a re-render the walls of the first pass count as known, with their direction.
        const Incidence inc =
            wall_incidence(cell, (along * b.c - across * b.s) / r, (along * b.s + across * b.c) / r,
                           wall ? prior_logodds_.data() : logodds_.data());
        k.incidence = static_cast<uint8_t>(inc);
        const bool grazed = inc == Incidence::Grazing;
        if (grazed || l >= free_stop_logodds_ || wall) {
          const float from = grazed ? k.range_m : k.range_m + static_cast<float>(half);
          const double h = 0.7072 * res / std::max(along, half);
          for (int32_t bin = bin_of(ts - h); bin <= bin_of(ts + h); ++bin) {
            block_m_[size_t(bin)] = std::min(block_m_[size_t(bin)], from);
          }
        }
      }
      if (before >= kMinWeight && tan_off <= b.tan_free) {
        free_cells_.push_back(k);
      }
      if (on_arc >= kMinWeight) {
        arc_cells_.push_back(k);
      }
    }
  }
}

void GlobalMap::score_arc(const Beam& b) {
  const SonarTable& table = *sonar_table_;
  const float hidden_m = static_cast<float>(b.half_depth_m);
  double silent = 1.0;
  for (ConeCell& k : arc_cells_) {
    k.detect = 0.0f;
    k.q = 0.0f;
    if (k.range_m > block_m_[size_t(k.bin)] + hidden_m) {
      continue;  // hidden behind a known obstacle: cannot have returned the echo
    }
    const double l = double(logodds_[size_t(k.index)]);
    double d = double(table.detect(k.range_m, k.tan_off));
    switch (static_cast<Incidence>(k.incidence)) {
      case Incidence::Grazing:
        d = 0.0;  // a wall met past the critical incidence returns nothing
        break;
      case Incidence::Facing:
        d = double(table.strength(k.range_m, k.tan_off));  // a wall facing the beam echoes
        break;
      case Incidence::NoWall:
        break;
    }
    k.detect = static_cast<float>(d * double(k.on_arc));
    k.q = static_cast<float>(double(k.detect) / (1.0 + std::exp(-l)));
    silent *= 1.0 - double(k.q);
  }
  for (ConeCell& k : arc_cells_) {
    k.q = k.detect > 0.0f ? static_cast<float>(arc_occupied_delta(
                                k.detect, silent / (1.0 - double(k.q)), cfg_.sonar.false_echo_prob))
                          : 0.0f;
  }
}

void GlobalMap::apply_cone() {
  const SonarTable& table = *sonar_table_;
  for (const ConeCell& k : free_cells_) {
    if (k.range_m >= block_m_[size_t(k.bin)]) {
      continue;
    }
    const double d =
        k.before >= 0.999f
            ? double(table.free_delta(k.range_m, k.tan_off))
            : std::log1p(-double(table.detect(k.range_m, k.tan_off)) * double(k.before));
    set_logodds_local(k.index, k.cell, double(logodds_[size_t(k.index)]) + d);
  }
  for (const ConeCell& k : arc_cells_) {
    if (k.q > 0.0f) {
      set_logodds_local(k.index, k.cell, double(logodds_[size_t(k.index)]) + double(k.q));
    }
  }
}

void GlobalMap::integrate_no_echo(const SonarReading& reading, double extent_m) {
  const double res = cfg_.resolution_m;
  const double half = 0.5 * res;
  const double c = std::cos(reading.theta_rad);
  const double s = std::sin(reading.theta_rad);
  const double ex = reading.x_m + extent_m * c;
  const double ey = reading.y_m + extent_m * s;
  const Cell lo = cell_of(std::min(reading.x_m, ex) - res, std::min(reading.y_m, ey) - res);
  const Cell hi = cell_of(std::max(reading.x_m, ex) + res, std::max(reading.y_m, ey) + res);
  ensure_contains(lo, hi);
  free_cells_.clear();
  float stop_m = kNoBlock;
  for (int32_t y = lo.y; y <= hi.y; ++y) {
    const double dy = (y + 0.5) * res - reading.y_m;
    const double dx0 = (lo.x + 0.5) * res - reading.x_m;
    double along = dx0 * c + dy * s;
    double across = -dx0 * s + dy * c;
    for (int32_t x = lo.x; x <= hi.x; ++x, along += res * c, across -= res * s) {
      if (along < 0.0 || along >= extent_m || std::fabs(across) > half) {
        continue;
      }
      const Cell cell{x, y};
      const int64_t i = local_index(cell);
      if (logodds_[size_t(i)] > 0.0f || prior_wall(i)) {
        stop_m = std::min(stop_m, static_cast<float>(along));
      }
      free_cells_.push_back(
          ConeCell{i, cell, static_cast<float>(along), 0.0f, 0, 1.0f, 0.0f, 0.0f, 0.0f, 0});
    }
  }
  const double w = cfg_.sonar.no_echo_weight;
  for (const ConeCell& k : free_cells_) {
    if (k.range_m < stop_m) {
      set_logodds_local(
          k.index, k.cell,
          double(logodds_[size_t(k.index)]) + w * sonar_table_->free_delta(k.range_m, 0.0));
    }
  }
}

}  // namespace hm::mapping

// Rationale
// - One pass over the sector's bounding box computes each cell's distance along and across the
//   beam incrementally (two additions per cell), its range with one square root and its angle
//   from the axis as a tangent; the model's increments come from SonarTable, so cells well
//   before the echo need no trigonometric function or logarithm. Only the thin band around the
//   measured range (O(range / cell) cells) evaluates log1p, exp and log.
// - Free evidence is blocked per angular bin (64 across the cone, uniform in the tangent): a
//   blocking cell covers the bins of its footprint, so a diagonal wall, whose cells touch only at
//   corners, still closes every bin behind it.
// - The arc is scored against the map as it was before the reading (pass 2 before pass 3), so
//   the result does not depend on the order in which the cone's cells are visited.
// - The wall test reads occupied evidence in a 5 x 5 block (a 25 cm square at 5 cm cells): enough
//   cells to tell a line from a corner, small enough that the two walls of a corner do not merge.
// - Re-render knowing the walls (rerender_knowing_walls). A wall met past the critical incidence
//   returns nothing, so a reading whose echo came from farther away clears straight through it,
//   and until the wall is mapped (head-on, from elsewhere) nothing stops that: the blocking above
//   only shields what comes after. The cells behind stay cleared, since no later beam reaches
//   them (thesis_room, noise-free robot: wedges of free floor inside the wall blocks, walls as
//   free 0.080). Replaying every reading in its order with the end's Occupied cells, and their
//   wall directions from the end's layer, blocking from the first reading on closes those leaks
//   (0.034 there; the suite's noise-free mean 0.035 -> 0.016, the thesis robot's 0.226 -> 0.175,
//   at 0.002-0.005 of coverage and accuracy: tools/quality --seeds 1 2 3). Walls the first
//   pass cleared entirely stay cleared; phantom walls of the end block too, which is the
//   coverage the re-render costs.
