// load_world(): map_server YAML plus its image into a World (see world.hpp).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "hm/sim/sim_error.hpp"
#include "hm/sim/world.hpp"

namespace hm {
namespace sim {

namespace {

std::string dir_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

const YAML::Node required(const YAML::Node& doc, const std::string& path, const char* key) {
  const YAML::Node n = doc[key];
  if (!n) throw SimError(path, std::string("missing key '") + key + "'");
  return n;
}

double number(const YAML::Node& n, const std::string& path, const std::string& key,
              const char* expected) {
  try {
    if (!n.IsScalar()) throw YAML::Exception(YAML::Mark(), "not a scalar");
    const double v = n.as<double>();
    if (!std::isfinite(v)) throw YAML::Exception(YAML::Mark(), "not finite");
    return v;
  } catch (const YAML::Exception&) {
    throw SimError(path, "bad value for '" + key + "': expected " + expected);
  }
}

std::vector<double> number_list(const YAML::Node& n, const std::string& path,
                                const std::string& key, size_t count, const char* expected) {
  if (!n.IsSequence() || n.size() != count)
    throw SimError(path, "bad value for '" + key + "': expected " + expected);
  std::vector<double> out;
  for (size_t i = 0; i < count; ++i) out.push_back(number(n[i], path, key, expected));
  return out;
}

std::string fmt_m(double v) {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << v;
  return s.str();
}

}  // namespace

World load_world(const std::string& yaml_path) {
  {
    std::ifstream probe(yaml_path);
    if (!probe) throw SimError(yaml_path, "cannot open file");
  }
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(yaml_path);
  } catch (const YAML::Exception& e) {
    throw SimError(yaml_path,
                   "bad YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ")");
  }
  if (!doc.IsMap()) throw SimError(yaml_path, "bad YAML: expected a mapping of keys");

  const YAML::Node image_node = required(doc, yaml_path, "image");
  if (!image_node.IsScalar() || image_node.as<std::string>().empty())
    throw SimError(yaml_path, "bad value for 'image': expected a file name");
  const std::string image_name = image_node.as<std::string>();
  const double res = number(required(doc, yaml_path, "resolution"), yaml_path, "resolution",
                            "a positive number (m/cell)");
  if (!(res > 0.0))
    throw SimError(yaml_path, "bad value for 'resolution': expected a positive number (m/cell)");
  const std::vector<double> origin =
      number_list(required(doc, yaml_path, "origin"), yaml_path, "origin", 3, "[x, y, yaw]");
  const double negate_v = number(required(doc, yaml_path, "negate"), yaml_path, "negate", "0 or 1");
  if (negate_v != 0.0 && negate_v != 1.0)
    throw SimError(yaml_path, "bad value for 'negate': expected 0 or 1");
  const double occ = number(required(doc, yaml_path, "occupied_thresh"), yaml_path,
                            "occupied_thresh", "a number in [0, 1]");
  const double fre = number(required(doc, yaml_path, "free_thresh"), yaml_path, "free_thresh",
                            "a number in [0, 1]");
  if (occ < 0.0 || occ > 1.0)
    throw SimError(yaml_path, "bad value for 'occupied_thresh': expected a number in [0, 1]");
  if (fre < 0.0 || fre > 1.0)
    throw SimError(yaml_path, "bad value for 'free_thresh': expected a number in [0, 1]");
  if (fre > occ) throw SimError(yaml_path, "bad value for 'free_thresh': above occupied_thresh");
  MapMode mode = MapMode::Trinary;
  if (const YAML::Node m = doc["mode"]) {
    const std::string s = m.IsScalar() ? m.as<std::string>() : std::string();
    if (s == "trinary") {
      mode = MapMode::Trinary;
    } else if (s == "scale") {
      mode = MapMode::Scale;
    } else if (s == "raw") {
      mode = MapMode::Raw;
    } else {
      throw SimError(yaml_path,
                     "bad value for 'mode': expected trinary, scale or raw, got '" + s + "'");
    }
  }

  const std::string image_path =
      (!image_name.empty() && image_name[0] == '/') ? image_name : dir_of(yaml_path) + image_name;
  Image img;
  try {
    img = load_image(image_path);
  } catch (const SimError& e) {
    throw SimError(e.file(), e.problem() + " (image of " + yaml_path + ")");
  }

  const size_t w = static_cast<size_t>(img.width);
  const size_t h = static_cast<size_t>(img.height);
  const size_t n = static_cast<size_t>(img.channels);
  const bool has_alpha = img.channels == 2 || img.channels == 4;
  std::vector<int16_t> cells(w * h);
  for (size_t row = 0; row < h; ++row) {
    for (size_t col = 0; col < w; ++col) {
      const double* p = &img.data[(row * w + col) * n];
      // map_server (ROS 1 via SDL's RGBA surfaces, and nav2): the mean of R, G, B, with alpha as a
      // fourth channel in trinary mode. Gray counts as R = G = B.
      const size_t colour = has_alpha ? n - 1 : n;
      double sum = 0.0;
      for (size_t k = 0; k < colour; ++k) sum += p[k];
      double avg = sum / static_cast<double>(colour);
      const double alpha = has_alpha ? p[n - 1] : 255.0;
      if (has_alpha && mode == MapMode::Trinary) avg = (3.0 * avg + alpha) / 4.0;
      if (negate_v != 0.0) avg = 255.0 - avg;
      int16_t value;
      if (mode == MapMode::Raw) {
        value = static_cast<int16_t>(avg);
      } else {
        const double p_occ = (255.0 - avg) / 255.0;
        if (p_occ > occ) {
          value = kCellOccupied;
        } else if (p_occ < fre) {
          value = kCellFree;
        } else if (mode == MapMode::Trinary || alpha < 1.0) {
          value = kCellUnknown;
        } else {
          // occ == fre leaves only p_occ == occ here: the bottom of the scale, not 0 / 0.
          value = occ > fre ? static_cast<int16_t>(1.0 + 98.0 * (p_occ - fre) / (occ - fre)) : 1;
        }
      }
      cells[(h - 1 - row) * w + col] = value;  // image row 0 is the top of the map
    }
  }

  World world(img.width, img.height, res, Pose2{origin[0], origin[1], origin[2]}, std::move(cells),
              mode, occ, fre);
  world.negate_ = negate_v != 0.0;
  world.source_path_ = yaml_path;

  if (const YAML::Node s = doc["start"]) {
    const std::vector<double> v = number_list(s, yaml_path, "start", 3, "[x, y, theta]");
    int ix, iy;
    if (!world.cell_of(v[0], v[1], ix, iy))
      throw SimError(yaml_path,
                     "start pose (" + fmt_m(v[0]) + ", " + fmt_m(v[1]) + ") is outside the map");
    if (world.is_solid(ix, iy))
      throw SimError(yaml_path,
                     "start pose (" + fmt_m(v[0]) + ", " + fmt_m(v[1]) + ") is inside a wall");
    world.start_ = Pose2{v[0], v[1], v[2]};
  }
  if (const YAML::Node l = doc["lights"]) {
    if (!l.IsSequence())
      throw SimError(yaml_path, "bad value for 'lights': expected [[x, y, z, candela], ...]");
    for (const YAML::Node& e : l) {
      const std::vector<double> v =
          number_list(e, yaml_path, "lights", 4, "[[x, y, z, candela], ...]");
      world.lights_.push_back(LightSource{v[0], v[1], v[2], v[3]});
    }
  }
  if (const YAML::Node t = doc["tape"]) {
    if (!t.IsSequence())
      throw SimError(yaml_path, "bad value for 'tape': expected [[x0, y0, x1, y1, width], ...]");
    for (const YAML::Node& e : t) {
      const std::vector<double> v =
          number_list(e, yaml_path, "tape", 5, "[[x0, y0, x1, y1, width], ...]");
      world.tapes_.push_back(TapeLine{v[0], v[1], v[2], v[3], v[4]});
    }
  }
  return world;
}

}  // namespace sim
}  // namespace hm

// Notes
// - Pixel to cell follows ROS 1 map_server's image_loader: average R, G, B (alpha joins as a
//   fourth channel in trinary mode and is left out otherwise), negate, p = (255 - avg) / 255,
//   p > occupied_thresh -> 100, p < free_thresh -> 0, else -1 (trinary) or
//   1 + 98 (p - free) / (occ - free) (scale; a fully transparent pixel is -1). Raw stores the
//   truncated average 0..255. (The PROVENANCE note says alpha is ignored in trinary mode; both
//   upstream loaders average it in, so an opaque alpha of 255 brightens a pixel.)
