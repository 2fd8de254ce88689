/// @file
/// PGM/YAML, PNG, CSV and JSON writers (see export.hpp).
#include "hm/bridge/mapping/export.hpp"

#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace hm::mapping {

namespace {

IoResult fail(const std::string& path, const std::string& what) {
  return IoResult{false, path + ": " + what};
}

IoResult write_file(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) {
    return fail(path, std::string("cannot open for writing: ") + std::strerror(errno));
  }
  f.write(bytes.data(), std::streamsize(bytes.size()));
  f.close();
  if (!f) {
    return fail(path, "write failed");
  }
  return IoResult{};
}

std::string base_name(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

int32_t region_w(const ExportRegion& r) {
  return r.hi.x - r.lo.x + 1;
}
int32_t region_h(const ExportRegion& r) {
  return r.hi.y - r.lo.y + 1;
}

// PGM (P5) of region with pixel(c) per cell, row 0 = top.
template <typename F>
std::string pgm_bytes(const ExportRegion& region, F pixel) {
  const int32_t w = region_w(region);
  const int32_t h = region_h(region);
  std::string out = "P5\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n";
  const size_t header = out.size();
  out.resize(header + size_t(w) * size_t(h));
  size_t k = header;
  for (int32_t row = 0; row < h; ++row) {
    const int32_t y = region.hi.y - row;
    for (int32_t x = region.lo.x; x <= region.hi.x; ++x) {
      out[k++] = static_cast<char>(pixel(Cell{x, y}));
    }
  }
  return out;
}

std::string num(double v) {
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

struct Canvas {
  int32_t w;
  int32_t h;
  std::vector<uint8_t> rgb;
  void put(int32_t x, int32_t y, uint8_t r, uint8_t g, uint8_t b) {
    if (x < 0 || y < 0 || x >= w || y >= h) {
      return;
    }
    const size_t i = (size_t(y) * size_t(w) + size_t(x)) * 3;
    rgb[i] = r;
    rgb[i + 1] = g;
    rgb[i + 2] = b;
  }
  void square(int32_t cx, int32_t cy, int32_t half, uint8_t r, uint8_t g, uint8_t b) {
    for (int32_t y = cy - half; y <= cy + half; ++y) {
      for (int32_t x = cx - half; x <= cx + half; ++x) {
        put(x, y, r, g, b);
      }
    }
  }
  void disc(int32_t cx, int32_t cy, int32_t rad, uint8_t r, uint8_t g, uint8_t b) {
    for (int32_t y = -rad; y <= rad; ++y) {
      for (int32_t x = -rad; x <= rad; ++x) {
        if (x * x + y * y <= rad * rad) {
          put(cx + x, cy + y, r, g, b);
        }
      }
    }
  }
};

}  // namespace

ExportRegion export_region(const GlobalMap& map, int32_t margin_cells) {
  Cell lo{};
  Cell hi{};
  if (!map.observed_bounds(lo, hi)) {
    return ExportRegion{Cell{0, 0}, Cell{0, 0}};
  }
  return ExportRegion{Cell{lo.x - margin_cells, lo.y - margin_cells},
                      Cell{hi.x + margin_cells, hi.y + margin_cells}};
}

uint8_t pgm_value(CellClass c) {
  switch (c) {
    case CellClass::Free:
      return 254;
    case CellClass::Occupied:
      return 0;
    case CellClass::Unknown:
      break;
  }
  return 205;
}

IoResult write_map_pgm_yaml(const GlobalMap& map, const std::string& pgm_path,
                            const std::string& yaml_path, const ExportRegion& region) {
  IoResult r =
      write_file(pgm_path, pgm_bytes(region, [&](Cell c) { return pgm_value(map.cell_class(c)); }));
  if (!r.ok) {
    return r;
  }
  const double res = map.resolution_m();
  std::string yaml;
  yaml += "image: " + base_name(pgm_path) + "\n";
  yaml += "resolution: " + num(res) + "\n";
  yaml += "origin: [" + num(region.lo.x * res) + ", " + num(region.lo.y * res) + ", 0.0]\n";
  yaml += "negate: 0\n";
  yaml += "occupied_thresh: 0.65\n";
  yaml += "free_thresh: 0.196\n";
  yaml += "mode: trinary\n";
  yaml += "# HandyMap classification from the log-odds layer: occupied when P >= " +
          num(map.config().occupied_prob) + ", free when P <= " + num(map.config().free_prob) +
          " (log-odds " + num(map.occupied_logodds()) + " / " + num(map.free_logodds()) + ")\n";
  return write_file(yaml_path, yaml);
}

IoResult write_counts_pgm(const GlobalMap& map, const std::string& path,
                          const ExportRegion& region) {
  return write_file(path, pgm_bytes(region, [&](Cell c) -> uint8_t {
                      const uint8_t code = map.count_code(c);
                      if (code == 0) {
                        return 205;
                      }
                      const int32_t k = code - 1;
                      return static_cast<uint8_t>(254 - (k * 254 + 7) / 14);
                    }));
}

Trajectory true_trajectory(std::vector<Point2> points) {
  return Trajectory{std::move(points), 0, 170, 0};
}

Trajectory estimated_trajectory(std::vector<Point2> points) {
  return Trajectory{std::move(points), 220, 0, 0};
}

IoResult write_map_png(const GlobalMap& map, const std::string& path, const ExportRegion& region,
                       const std::vector<Trajectory>& trajectories,
                       const std::vector<Frontier>* frontiers, int32_t scale) {
  const int32_t w = region_w(region);
  const int32_t h = region_h(region);
  if (scale <= 0) {
    scale = std::clamp(1024 / std::max(w, h), 1, 8);
  }
  Canvas cv{w * scale, h * scale, std::vector<uint8_t>(size_t(w * scale) * size_t(h * scale) * 3)};
  for (int32_t row = 0; row < h; ++row) {
    const int32_t y = region.hi.y - row;
    for (int32_t x = region.lo.x; x <= region.hi.x; ++x) {
      const CellClass c = map.cell_class(Cell{x, y});
      const uint8_t v = c == CellClass::Free ? 255 : (c == CellClass::Occupied ? 0 : 205);
      const int32_t px = (x - region.lo.x) * scale;
      const int32_t py = row * scale;
      for (int32_t dy = 0; dy < scale; ++dy) {
        uint8_t* p = &cv.rgb[(size_t(py + dy) * size_t(cv.w) + size_t(px)) * 3];
        std::memset(p, v, size_t(scale) * 3);
      }
    }
  }
  if (frontiers != nullptr) {
    for (const Frontier& f : *frontiers) {
      for (const Cell& c : f.cells) {
        if (c.x < region.lo.x || c.x > region.hi.x || c.y < region.lo.y || c.y > region.hi.y) {
          continue;
        }
        const int32_t px = (c.x - region.lo.x) * scale;
        const int32_t py = (region.hi.y - c.y) * scale;
        for (int32_t dy = 0; dy < scale; ++dy) {
          for (int32_t dx = 0; dx < scale; ++dx) {
            cv.put(px + dx, py + dy, 30, 110, 255);
          }
        }
      }
    }
  }
  const double res = map.resolution_m();
  auto to_px = [&](const Point2& p, int32_t& px, int32_t& py) {
    px = static_cast<int32_t>(std::floor((p.x_m / res - region.lo.x) * scale));
    py = static_cast<int32_t>(std::floor((region.hi.y + 1 - p.y_m / res) * scale));
  };
  const int32_t half = std::max(scale / 4, 0);
  for (const Trajectory& t : trajectories) {
    for (size_t i = 1; i < t.points.size(); ++i) {
      int32_t x0 = 0;
      int32_t y0 = 0;
      int32_t x1 = 0;
      int32_t y1 = 0;
      to_px(t.points[i - 1], x0, y0);
      to_px(t.points[i], x1, y1);
      const int32_t steps = std::max(std::abs(x1 - x0), std::abs(y1 - y0));
      for (int32_t s = 0; s <= steps; ++s) {
        const double a = steps == 0 ? 0.0 : double(s) / steps;
        cv.square(static_cast<int32_t>(std::lround(x0 + a * (x1 - x0))),
                  static_cast<int32_t>(std::lround(y0 + a * (y1 - y0))), half, t.r, t.g, t.b);
      }
    }
    if (!t.points.empty()) {
      int32_t x = 0;
      int32_t y = 0;
      const int32_t mark = std::max(6, scale);
      to_px(t.points.front(), x, y);
      cv.disc(x, y, mark, t.r, t.g, t.b);
      to_px(t.points.back(), x, y);
      cv.square(x, y, mark, t.r, t.g, t.b);
    }
  }
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  img.width = png_uint_32(cv.w);
  img.height = png_uint_32(cv.h);
  img.format = PNG_FORMAT_RGB;
  if (png_image_write_to_file(&img, path.c_str(), 0, cv.rgb.data(), 0, nullptr) == 0) {
    const std::string msg = img.message;
    png_image_free(&img);
    return fail(path, "PNG write failed: " + msg);
  }
  return IoResult{};
}

IoResult write_gray_images(const std::string& pgm_path, const std::string& png_path, int32_t w,
                           int32_t h, const std::vector<uint8_t>& gray, int32_t png_scale) {
  if (w <= 0 || h <= 0 || gray.size() != size_t(w) * size_t(h) || png_scale <= 0) {
    return fail(pgm_path, "no image to write (" + std::to_string(w) + " x " + std::to_string(h) +
                              ", " + std::to_string(gray.size()) + " pixels)");
  }
  std::string pgm = "P5\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n";
  pgm.append(reinterpret_cast<const char*>(gray.data()), gray.size());
  IoResult r = write_file(pgm_path, pgm);
  if (!r.ok) return r;
  const int32_t sw = w * png_scale;
  std::vector<uint8_t> px(size_t(sw) * size_t(h * png_scale));
  for (int32_t row = 0; row < h * png_scale; ++row) {
    for (int32_t col = 0; col < sw; ++col) {
      px[size_t(row) * size_t(sw) + size_t(col)] =
          gray[size_t(row / png_scale) * size_t(w) + size_t(col / png_scale)];
    }
  }
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  img.width = png_uint_32(sw);
  img.height = png_uint_32(h * png_scale);
  img.format = PNG_FORMAT_GRAY;
  if (png_image_write_to_file(&img, png_path.c_str(), 0, px.data(), 0, nullptr) == 0) {
    const std::string msg = img.message;
    png_image_free(&img);
    return fail(png_path, "PNG write failed: " + msg);
  }
  return IoResult{};
}

IoResult write_cells_csv(const GlobalMap& map, const std::string& path, CsvLayer layer) {
  std::string out = "x,y,value\n";
  char line[96];
  for (int32_t ly = 0; ly < map.height(); ++ly) {
    for (int32_t lx = 0; lx < map.width(); ++lx) {
      const Cell c{map.origin_x() + lx, map.origin_y() + ly};
      if (layer == CsvLayer::Counts) {
        const uint8_t code = map.count_code(c);
        if (code == 0) {
          continue;
        }
        std::snprintf(line, sizeof line, "%d,%d,%d\n", c.x, c.y, code - 1);
      } else {
        if (!map.logodds_seen(c)) {
          continue;
        }
        const double l = map.logodds(c);
        std::snprintf(line, sizeof line, "%d,%d,%.4f\n", c.x, c.y, 1.0 - 1.0 / (1.0 + std::exp(l)));
      }
      out += line;
    }
  }
  return write_file(path, out);
}

IoResult JsonReport::write(const std::string& path) const {
  return write_file(path, json_.dump(2) + "\n");
}

IoResult export_all(const GlobalMap& map, const std::string& dir,
                    const std::vector<Trajectory>& trajectories,
                    const std::vector<Frontier>* frontiers) {
  const ExportRegion region = export_region(map);
  IoResult r = write_map_pgm_yaml(map, dir + "/map.pgm", dir + "/map.yaml", region);
  if (r.ok) {
    r = write_map_png(map, dir + "/map.png", region, trajectories, frontiers);
  }
  if (r.ok) {
    r = write_counts_pgm(map, dir + "/counts.pgm", region);
  }
  if (r.ok) {
    r = write_cells_csv(map, dir + "/cells.csv", CsvLayer::Counts);
  }
  return r;
}

IoResult export_run(const GlobalMap& map, const std::string& dir,
                    const std::vector<Trajectory>& trajectories,
                    const std::vector<Frontier>* frontiers, const nlohmann::ordered_json& report) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return IoResult{false, dir + ": cannot create directory: " + ec.message()};
  IoResult r = export_all(map, dir, trajectories, frontiers);
  if (!r.ok) return r;
  JsonReport json;
  if (report.is_object()) {
    for (auto it = report.begin(); it != report.end(); ++it) json.set(it.key(), it.value());
  }
  return json.write(dir + "/report.json");
}

}  // namespace hm::mapping
