// Ground-truth worlds: ROS map_server maps (YAML + PGM/PNG/BMP) with the robot's start pose and the
// floor features (light sources, tape lines) the Handy Board sensors see.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hm/bridge/geometry/geometry.hpp"

namespace hm {
namespace sim {

/// A planar pose (hm::geo): in the world frame (the frame map_server's `origin` is given in) unless
/// a name says otherwise.
using geo::Pose2;

/// map_server's three ways of turning pixels into cell values.
enum class MapMode { Trinary, Scale, Raw };

/// A point light for the light sensors (inverse-square law).
struct LightSource {
  double x_m = 0.0;
  double y_m = 0.0;
  double height_m = 0.0;      ///< above the floor
  double intensity_cd = 0.0;  ///< luminous intensity; illuminance at 1 m is intensity_cd lux
};

/// A straight strip of dark tape on the floor for the ground reflectance sensor.
struct TapeLine {
  double x0_m = 0.0, y0_m = 0.0, x1_m = 0.0, y1_m = 0.0;
  double width_m = 0.0;
};

/// First solid cell along a ray.
struct RayHit {
  bool hit = false;       ///< false: nothing solid within max_range_m
  double range_m = 0.0;   ///< distance from the ray start to the entry point of the solid cell
  int ix = -1, iy = -1;   ///< the solid cell (may lie outside the map: the border counts as wall)
  double normal_x = 0.0;  ///< unit surface normal at the hit, world frame, pointing into free space
  double normal_y = 0.0;
};

/// Occupancy values as nav_msgs/OccupancyGrid: 100 occupied, 0 free, -1 unknown (Trinary);
/// 0..100 or -1 (Scale); the averaged pixel 0..255 (Raw, ROS 1 semantics).
constexpr int16_t kCellOccupied = 100;
constexpr int16_t kCellFree = 0;
constexpr int16_t kCellUnknown = -1;

/// A loaded world. Cell (ix, iy) has iy = 0 at the BOTTOM of the image (the image's last row), as
/// in map_server; the lower-left corner of cell (0, 0) is at `origin`.
class World {
 public:
  /// Build a world from cells in OccupancyGrid order (index = iy * width + ix). Sizes must match
  /// (throws std::invalid_argument otherwise). Used by tests and generators.
  World(int width_cells, int height_cells, double resolution_m, Pose2 origin,
        std::vector<int16_t> cells, MapMode mode = MapMode::Trinary, double occupied_thresh = 0.65,
        double free_thresh = 0.196);

  /// Map width in cells (> 0).
  int width_cells() const { return width_; }
  /// Map height in cells (> 0).
  int height_cells() const { return height_; }
  /// Cell edge length, metres.
  double resolution_m() const { return resolution_m_; }
  /// Pose of the lower-left corner of cell (0, 0) in the world frame.
  Pose2 origin() const { return origin_; }
  /// The YAML's mode (Trinary when absent).
  MapMode mode() const { return mode_; }
  /// The YAML's negate flag.
  bool negate() const { return negate_; }
  /// The YAML's thresholds, in [0, 1].
  double occupied_thresh() const { return occupied_thresh_; }
  /// See occupied_thresh().
  double free_thresh() const { return free_thresh_; }
  /// The YAML file this world came from ("" when built in memory).
  const std::string& source_path() const { return source_path_; }
  /// All cells, OccupancyGrid order.
  const std::vector<int16_t>& cells() const { return cells_; }
  /// Value of cell (ix, iy); kCellUnknown outside the map.
  int16_t cell(int ix, int iy) const;
  /// True when (ix, iy) is a wall for physics and sonar: occupied (value in
  /// (100 * occupied_thresh, 100]), or outside the map. Unknown cells are not solid.
  bool is_solid(int ix, int iy) const;
  /// World point -> map frame (metres from the origin corner, along the map's axes).
  void world_to_map(double x_m, double y_m, double& mx_m, double& my_m) const;
  /// Map frame -> world point.
  void map_to_world(double mx_m, double my_m, double& x_m, double& y_m) const;
  /// The cell holding world point (x_m, y_m); false (ix, iy still set) when outside the map.
  bool cell_of(double x_m, double y_m, int& ix, int& iy) const;
  /// True when the world point lies in a solid cell (or outside the map).
  bool point_solid(double x_m, double y_m) const;
  /// True when a disc of radius_m centred at (x_m, y_m) overlaps no solid cell.
  bool disc_free(double x_m, double y_m, double radius_m) const;
  /// Cast a ray from (x_m, y_m) along heading theta_rad (world frame) up to max_range_m. The normal
  /// is estimated from the cells within normal_window_cells (>= 1) of the hit point; the map
  /// border counts as wall. Returns hit = false when nothing solid is within range. With
  /// with_normal false the normal is not estimated (normal_x, normal_y stay 0; the rest is the
  /// same to the bit), for callers that need only the range or estimate it for a few rays later.
  RayHit raycast(double x_m, double y_m, double theta_rad, double max_range_m,
                 int normal_window_cells = 5, bool with_normal = true) const;
  /// Number of cells with value kCellOccupied / kCellFree / kCellUnknown.
  size_t count(int16_t value) const;

  /// Start pose from the YAML `start` key, if any.
  const std::optional<Pose2>& start() const { return start_; }
  /// Light sources from the YAML `lights` key (may be empty).
  const std::vector<LightSource>& lights() const { return lights_; }
  /// Tape lines from the YAML `tape` key (may be empty).
  const std::vector<TapeLine>& tapes() const { return tapes_; }
  /// Replace the start pose (not checked against walls).
  void set_start(const Pose2& p) { start_ = p; }
  /// Replace the light sources.
  void set_lights(std::vector<LightSource> l) { lights_ = std::move(l); }
  /// Replace the tape lines.
  void set_tapes(std::vector<TapeLine> t) { tapes_ = std::move(t); }

 private:
  friend World load_world(const std::string& yaml_path);

  void rebuild_solid();

  int width_ = 0;
  int height_ = 0;
  double resolution_m_ = 0.0;
  Pose2 origin_;
  double cos_origin_ = 1.0, sin_origin_ = 0.0;
  MapMode mode_ = MapMode::Trinary;
  bool negate_ = false;
  double occupied_thresh_ = 0.65;
  double free_thresh_ = 0.196;
  std::string source_path_;
  std::vector<int16_t> cells_;
  std::vector<uint8_t> solid_;          ///< 1 where is_solid, same order as cells_
  std::vector<float> clearance_cells_;  ///< lower bound of the distance to a solid cell centre
  std::optional<Pose2> start_;
  std::vector<LightSource> lights_;
  std::vector<TapeLine> tapes_;
};

/// Load a map_server YAML (keys image, resolution, origin, negate, occupied_thresh, free_thresh,
/// mode; extensions start: [x, y, theta], lights: [[x, y, z, cd], ...],
/// tape: [[x0, y0, x1, y1, width], ...]) and its image (PGM P2/P5 8/16-bit, PPM P3/P6, PNG, BMP
/// uncompressed 8/24/32-bit). Throws SimError naming the file and the problem (missing file,
/// missing key, bad value, truncated image, size mismatch, unsupported format, start pose outside
/// the map or inside a wall).
World load_world(const std::string& yaml_path);

/// The world file a command-line argument names: an existing path as it is; otherwise a bare
/// name NAME for host_sim/worlds/NAME.yaml and shared/NAME for ../shared/worlds/NAME.yaml (the
/// names tools/quality uses). Returns @p arg unchanged when nothing matches, so that the loader's
/// "cannot open file" names what the user typed.
std::string resolve_world_path(const std::string& arg);

/// The names resolve_world_path() knows in host_sim/worlds, sorted, for error messages.
std::vector<std::string> suite_world_names();

/// A decoded image: row 0 is the TOP row; samples on the 0..255 scale (16-bit data is rescaled).
struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;          ///< 1 gray, 2 gray+alpha, 3 RGB, 4 RGBA
  std::vector<double> data;  ///< row-major, `channels` values per pixel, each in [0, 255]
};

/// Decode an image file (format from its magic bytes). Throws SimError naming the file on a missing
/// file, truncated data, a size mismatch between header and data, or an unsupported format.
Image load_image(const std::string& path);

}  // namespace sim
}  // namespace hm
