/// @file
/// Map export: ROS map_server PGM + YAML (trinary: 254 free, 0 occupied, 205 unknown; row 0 = top,
/// YAML origin = lower-left corner of the lower-left cell), a PNG with trajectory overlays, the
/// HIMM counts layer as PGM, a CSV of cells, and a JSON report.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hm/bridge/mapping/frontiers.hpp"
#include "hm/bridge/mapping/global_map.hpp"

namespace hm::mapping {

/// Outcome of a file write: ok, or an error naming the file and the problem.
struct IoResult {
  bool ok = true;
  std::string error;
};

/// Inclusive rectangle of global cells to export.
struct ExportRegion {
  Cell lo;
  Cell hi;
};

/// The observed bounds of map (either layer) grown by margin_cells (>= 0) on every side; a single
/// cell at (0, 0) when nothing was observed.
ExportRegion export_region(const GlobalMap& map, int32_t margin_cells = 2);

/// PGM byte for a class: 254 Free, 0 Occupied, 205 Unknown (map_server trinary convention).
uint8_t pgm_value(CellClass c);

/// Writes the class layer over region as binary PGM (P5, maxval 255, row 0 = region.hi.y) and the
/// map_server YAML next to it: image (the PGM's file name), resolution, origin [x, y, 0.0] of the
/// lower-left corner of cell region.lo, negate 0, occupied_thresh 0.65 / free_thresh 0.196 (how a
/// map_server decodes 254/0/205: p = (255 - v)/255, so 205 -> 0.196 is unknown), mode trinary, and
/// a comment line stating the map's own log-odds classification thresholds.
IoResult write_map_pgm_yaml(const GlobalMap& map, const std::string& pgm_path,
                            const std::string& yaml_path, const ExportRegion& region);

/// Writes the HIMM counts layer over region as binary PGM (row 0 = top): never observed = 205,
/// HIMM count k (code k + 1, 0..14) = 254 - round(k * 254 / 14), so count 0 is white, 14 black.
IoResult write_counts_pgm(const GlobalMap& map, const std::string& path,
                          const ExportRegion& region);

/// Writes a w x h grey image (gray row by row, row 0 = top) as binary PGM to @p pgm_path and as
/// a PNG with every pixel png_scale x png_scale (>= 1) to @p png_path. Fails, writing nothing, on
/// a size that does not match gray.
IoResult write_gray_images(const std::string& pgm_path, const std::string& png_path, int32_t w,
                           int32_t h, const std::vector<uint8_t>& gray, int32_t png_scale);

/// A polyline drawn on the PNG (world metres) in one colour.
struct Trajectory {
  std::vector<Point2> points;
  uint8_t r = 0;
  uint8_t g = 0;
  uint8_t b = 0;
};

/// Colours of the standard overlays: true trajectory green, estimated trajectory red.
Trajectory true_trajectory(std::vector<Point2> points);
Trajectory estimated_trajectory(std::vector<Point2> points);

/// Writes an RGB PNG of the class layer over region, each cell scale x scale pixels (scale 0 =
/// auto: largest integer in 1..8 keeping the longer side <= 1024 px). Free white, occupied black,
/// unknown grey (205), frontier cells (optional, may be null) blue; each trajectory as a line
/// with a filled disc at its start and a filled square at its end (radius max(6 px, one cell)).
IoResult write_map_png(const GlobalMap& map, const std::string& path, const ExportRegion& region,
                       const std::vector<Trajectory>& trajectories,
                       const std::vector<Frontier>* frontiers = nullptr, int32_t scale = 0);

/// Which layer the CSV lists.
enum class CsvLayer : uint8_t {
  Counts = 0,     ///< cells the firmware observed; value = HIMM count 0..14
  Occupancy = 1,  ///< cells the log-odds layer touched; value = P(occupied) in [0, 1]
};

/// Writes the thesis's cell list: a header line "x,y,value", then one line per known cell in
/// row-major order (y, then x). x and y are global cell indices: the cell's centre is at
/// ((x + 0.5) * resolution, (y + 0.5) * resolution) metres; value as in CsvLayer.
IoResult write_cells_csv(const GlobalMap& map, const std::string& path, CsvLayer layer);

/// Key/value report written as pretty JSON in insertion order.
class JsonReport {
 public:
  /// Sets key to value (numbers, bools, strings, arrays, objects; NaN/inf become null).
  void set(const std::string& key, nlohmann::ordered_json value) { json_[key] = std::move(value); }
  /// The collected values.
  const nlohmann::ordered_json& json() const { return json_; }
  /// Writes the report to path (indent 2, trailing newline).
  IoResult write(const std::string& path) const;

 private:
  nlohmann::ordered_json json_ = nlohmann::ordered_json::object();
};

/// Writes dir/map.pgm, dir/map.yaml, dir/map.png (with the trajectories and frontiers),
/// dir/counts.pgm and dir/cells.csv (counts layer) over export_region(map). dir must exist.
IoResult export_all(const GlobalMap& map, const std::string& dir,
                    const std::vector<Trajectory>& trajectories,
                    const std::vector<Frontier>* frontiers = nullptr);

/// A run's export: creates dir (and its parents), writes export_all()'s files and dir/report.json
/// (report's keys in order). Returns the first failure (a directory that cannot be created names
/// it).
IoResult export_run(const GlobalMap& map, const std::string& dir,
                    const std::vector<Trajectory>& trajectories,
                    const std::vector<Frontier>* frontiers, const nlohmann::ordered_json& report);

}  // namespace hm::mapping
