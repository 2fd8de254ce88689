// bench-frontier: times frontier detection (full recomputation vs incremental) on 1000x1000 and
// 4000x4000 class grids in one run, the naive full scan on 1000x1000, and exporting a 1000x1000
// map. Prints a table; --json FILE also writes the figures (keys frontier_full_ms_1000,
// frontier_incremental_ms_1000, frontier_full_ms_4000, frontier_incremental_ms_4000,
// frontier_naive_ms_1000, export_ms_1000, plus workload details). --quick runs fewer steps.
//
// Workload: a partially explored map (a free region of radius N/4 around the centre, with random
// box obstacles, unknown elsewhere). Each step is one sonar sweep: a 40-degree cone of radius
// N/50 cells from a random frontier cell outward is revealed (unknown cells become free, or
// occupied inside an obstacle box, and the cone's far rim stays occupied with probability 0.3),
// giving a batch of changed cells. Full and incremental see the same sequence; the incremental
// result is checked against the full one after the run.
#include <unistd.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hm/bridge/mapping/export.hpp"
#include "hm/bridge/mapping/frontiers.hpp"

using hm::mapping::Cell;
using hm::mapping::CellClass;
using hm::mapping::ClassGridView;

namespace {

constexpr uint8_t kU = uint8_t(CellClass::Unknown);
constexpr uint8_t kF = uint8_t(CellClass::Free);
constexpr uint8_t kO = uint8_t(CellClass::Occupied);
using hm::geo::kPi;

double now_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct World {
  int32_t n = 0;
  std::vector<uint8_t> cls;       // current map
  std::vector<uint8_t> obstacle;  // ground truth obstacles
  ClassGridView view() const { return ClassGridView{cls.data(), n, n, -n / 2, -n / 2}; }
};

World make_world(int32_t n, std::mt19937& rng) {
  World w;
  w.n = n;
  w.cls.assign(size_t(n) * size_t(n), kU);
  w.obstacle.assign(size_t(n) * size_t(n), 0);
  std::uniform_int_distribution<int32_t> pos(0, n - 1);
  std::uniform_int_distribution<int32_t> size(2, std::max(3, n / 60));
  const int32_t boxes = n * n / 4000;
  for (int32_t b = 0; b < boxes; ++b) {
    const int32_t x0 = pos(rng);
    const int32_t y0 = pos(rng);
    const int32_t bw = size(rng);
    const int32_t bh = size(rng);
    for (int32_t y = y0; y < std::min(n, y0 + bh); ++y) {
      for (int32_t x = x0; x < std::min(n, x0 + bw); ++x) {
        w.obstacle[size_t(y) * size_t(n) + size_t(x)] = 1;
      }
    }
  }
  const double r = n / 4.0;
  for (int32_t y = 0; y < n; ++y) {
    for (int32_t x = 0; x < n; ++x) {
      const double dx = x - n / 2.0;
      const double dy = y - n / 2.0;
      // A ragged explored region: radius modulated with angle.
      const double a = std::atan2(dy, dx);
      const double rr = r * (1.0 + 0.15 * std::sin(5.0 * a) + 0.07 * std::sin(13.0 * a));
      if (dx * dx + dy * dy <= rr * rr) {
        const size_t i = size_t(y) * size_t(n) + size_t(x);
        w.cls[i] = w.obstacle[i] != 0 ? kO : kF;
      }
    }
  }
  return w;
}

// One sweep from a random frontier cell: returns the cells whose class changed.
std::vector<Cell> sweep(World& w, const std::vector<Cell>& frontier_cells, std::mt19937& rng) {
  std::vector<Cell> changed;
  if (frontier_cells.empty()) {
    return changed;
  }
  const ClassGridView v = w.view();
  const Cell c = frontier_cells[rng() % frontier_cells.size()];
  const int32_t cx = c.x - v.origin_x;
  const int32_t cy = c.y - v.origin_y;
  const double heading = std::atan2(cy - w.n / 2.0, cx - w.n / 2.0);
  const int32_t radius = std::max(10, w.n / 50);
  const double half = 20.0 * kPi / 180.0;
  std::bernoulli_distribution rim(0.3);
  for (int32_t y = std::max(0, cy - radius); y <= std::min(w.n - 1, cy + radius); ++y) {
    for (int32_t x = std::max(0, cx - radius); x <= std::min(w.n - 1, cx + radius); ++x) {
      const double dx = x - cx;
      const double dy = y - cy;
      const double r = std::hypot(dx, dy);
      if (r > radius) {
        continue;
      }
      double a = std::atan2(dy, dx) - heading;
      a = std::atan2(std::sin(a), std::cos(a));
      if (r > 0.5 && std::fabs(a) > half) {
        continue;
      }
      const size_t i = size_t(y) * size_t(w.n) + size_t(x);
      uint8_t k = w.obstacle[i] != 0 ? kO : kF;
      if (r > radius - 1.0 && rim(rng)) {
        k = kO;
      }
      if (w.cls[i] == kU && k != kU) {
        w.cls[i] = k;
        changed.push_back(Cell{v.origin_x + x, v.origin_y + y});
      }
    }
  }
  return changed;
}

struct FrontierFigures {
  double full_ms = 0.0;
  double incremental_ms = 0.0;
  double naive_ms = 0.0;
  double changed_per_step = 0.0;
  size_t frontier_cells = 0;
  size_t frontiers = 0;
  int steps = 0;
  bool match = false;
};

FrontierFigures bench_frontiers(int32_t n, int steps, int naive_steps, uint32_t seed) {
  std::mt19937 rng(seed);
  World w = make_world(n, rng);
  FrontierFigures fig;
  fig.steps = steps;
  hm::mapping::IncrementalFrontiers inc;
  inc.rebuild(w.view());
  std::vector<Cell> fcells;
  size_t changed_total = 0;
  int naive_done = 0;
  for (int s = 0; s < steps; ++s) {
    // Pick the sweep origin from the current frontier (not timed).
    fcells.clear();
    for (const auto& f : inc.frontiers()) {
      fcells.insert(fcells.end(), f.cells.begin(), f.cells.end());
    }
    const std::vector<Cell> changed = sweep(w, fcells, rng);
    changed_total += changed.size();
    double t0 = now_ms();
    const std::vector<hm::mapping::Frontier> full = hm::mapping::detect_frontiers_full(w.view());
    fig.full_ms += now_ms() - t0;
    t0 = now_ms();
    inc.update(w.view(), changed);
    const std::vector<hm::mapping::Frontier> incr = inc.frontiers();
    fig.incremental_ms += now_ms() - t0;
    if (naive_done < naive_steps) {
      t0 = now_ms();
      const std::vector<hm::mapping::Frontier> naive =
          hm::mapping::detect_frontiers_naive(w.view());
      fig.naive_ms += now_ms() - t0;
      ++naive_done;
      if (!(naive == full)) {
        std::fprintf(stderr, "bench-frontier: naive != full at step %d\n", s);
        std::exit(2);
      }
    }
    if (s == steps - 1) {
      fig.match = incr == full;
      fig.frontiers = full.size();
      for (const auto& f : full) {
        fig.frontier_cells += f.cells.size();
      }
    }
  }
  fig.full_ms /= steps;
  fig.incremental_ms /= steps;
  fig.naive_ms = naive_done > 0 ? fig.naive_ms / naive_done : 0.0;
  fig.changed_per_step = double(changed_total) / steps;
  return fig;
}

// Export timing: a 1000x1000 GlobalMap filled from the benchmark world.
double bench_export(int32_t n, int reps, uint32_t seed, double& pgm_ms, double& png_ms) {
  std::mt19937 rng(seed);
  const World w = make_world(n, rng);
  hm::mapping::MapConfig cfg;
  hm::mapping::GlobalMap map(cfg);
  map.ensure_contains(Cell{0, 0}, Cell{n - 1, n - 1});
  for (int32_t y = 0; y < n; ++y) {
    for (int32_t x = 0; x < n; ++x) {
      const uint8_t k = w.cls[size_t(y) * size_t(n) + size_t(x)];
      if (k != kU) {
        map.add_logodds(Cell{x, y}, k == kO ? 3.0 : -3.0);
        map.set_count_code(Cell{x, y}, k == kO ? 12 : 1);
      }
    }
  }
  (void)map.take_class_changes();
  char tmpl[] = "/tmp/hm-bench-export-XXXXXX";
  const char* dir = mkdtemp(tmpl);
  if (dir == nullptr) {
    std::perror("bench-frontier: mkdtemp");
    std::exit(2);
  }
  const hm::mapping::ExportRegion region{Cell{0, 0}, Cell{n - 1, n - 1}};
  const std::vector<hm::mapping::Trajectory> traj = {
      hm::mapping::true_trajectory({{1.0, 1.0}, {20.0, 25.0}, {40.0, 10.0}}),
      hm::mapping::estimated_trajectory({{1.0, 1.1}, {20.2, 25.0}, {40.1, 10.3}})};
  double total = 0.0;
  pgm_ms = 0.0;
  png_ms = 0.0;
  const std::string d = dir;
  for (int r = 0; r < reps; ++r) {
    const double t0 = now_ms();
    hm::mapping::IoResult res =
        hm::mapping::write_map_pgm_yaml(map, d + "/map.pgm", d + "/map.yaml", region);
    const double t1 = now_ms();
    if (res.ok) {
      res = hm::mapping::write_map_png(map, d + "/map.png", region, traj, nullptr, 1);
    }
    const double t2 = now_ms();
    if (res.ok) {
      res = hm::mapping::write_counts_pgm(map, d + "/counts.pgm", region);
    }
    if (res.ok) {
      res = hm::mapping::write_cells_csv(map, d + "/cells.csv", hm::mapping::CsvLayer::Counts);
    }
    const double t3 = now_ms();
    if (!res.ok) {
      std::fprintf(stderr, "bench-frontier: %s\n", res.error.c_str());
      std::exit(2);
    }
    pgm_ms += t1 - t0;
    png_ms += t2 - t1;
    total += t3 - t0;
  }
  for (const char* f : {"map.pgm", "map.yaml", "map.png", "counts.pgm", "cells.csv"}) {
    std::remove((d + "/" + f).c_str());
  }
  rmdir(dir);
  pgm_ms /= reps;
  png_ms /= reps;
  return total / reps;
}

}  // namespace

int main(int argc, char** argv) {
  std::string json_path;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0 && i + 1 < argc) {
      json_path = argv[++i];
    } else if (std::strcmp(argv[i], "--quick") == 0) {
      quick = true;
    } else {
      std::fprintf(stderr, "usage: %s [--json FILE] [--quick]\n", argv[0]);
      return 1;
    }
  }
  const int steps1000 = quick ? 10 : 60;
  const int steps4000 = quick ? 4 : 20;
  const int naive_steps = quick ? 2 : 5;
  const FrontierFigures f1 = bench_frontiers(1000, steps1000, naive_steps, 1);
  const FrontierFigures f4 = bench_frontiers(4000, steps4000, 0, 4);
  double pgm_ms = 0.0;
  double png_ms = 0.0;
  const double export_ms = bench_export(1000, quick ? 1 : 3, 7, pgm_ms, png_ms);

  std::printf(
      "frontier detection, ms per step (mean; one sonar-sweep batch of changed cells per step)\n");
  std::printf("%-10s %7s %10s %10s %12s %10s %10s %8s %6s\n", "grid", "steps", "changed",
              "frontier", "naive", "full", "incr", "full/inc", "match");
  for (const auto& [name, f] : {std::pair<const char*, const FrontierFigures&>{"1000x1000", f1},
                                std::pair<const char*, const FrontierFigures&>{"4000x4000", f4}}) {
    char naive[32] = "-";
    if (f.naive_ms > 0.0) {
      std::snprintf(naive, sizeof naive, "%.2f", f.naive_ms);
    }
    std::printf("%-10s %7d %10.0f %10zu %12s %10.3f %10.3f %8.1f %6s\n", name, f.steps,
                f.changed_per_step, f.frontier_cells, naive, f.full_ms, f.incremental_ms,
                f.full_ms / f.incremental_ms, f.match ? "yes" : "NO");
  }
  std::printf("naive / full on 1000x1000: %.1fx\n", f1.naive_ms / f1.full_ms);
  std::printf(
      "export 1000x1000 (map.pgm+yaml, map.png, counts.pgm, cells.csv): %.1f ms "
      "(pgm+yaml %.1f ms, png %.1f ms)\n",
      export_ms, pgm_ms, png_ms);
  if (!json_path.empty()) {
    nlohmann::ordered_json j;
    j["frontier_full_ms_1000"] = f1.full_ms;
    j["frontier_incremental_ms_1000"] = f1.incremental_ms;
    j["frontier_full_ms_4000"] = f4.full_ms;
    j["frontier_incremental_ms_4000"] = f4.incremental_ms;
    j["frontier_naive_ms_1000"] = f1.naive_ms;
    j["export_ms_1000"] = export_ms;
    j["export_pgm_yaml_ms_1000"] = pgm_ms;
    j["export_png_ms_1000"] = png_ms;
    j["frontier_changed_cells_per_step_1000"] = f1.changed_per_step;
    j["frontier_changed_cells_per_step_4000"] = f4.changed_per_step;
    j["frontier_cells_1000"] = f1.frontier_cells;
    j["frontier_cells_4000"] = f4.frontier_cells;
    j["frontier_steps_1000"] = f1.steps;
    j["frontier_steps_4000"] = f4.steps;
    j["frontier_incremental_matches_full"] = f1.match && f4.match;
    std::ofstream out(json_path);
    out << j.dump(2) << "\n";
    if (!out) {
      std::fprintf(stderr, "bench-frontier: cannot write %s\n", json_path.c_str());
      return 2;
    }
  }
  return (f1.match && f4.match) ? 0 : 3;
}
