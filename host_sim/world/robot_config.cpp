// Robot YAML parsing and the SimRobot assembly.
#include "hm/sim/robot_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "hm/sim/sim_error.hpp"

#ifndef HM_SIM_ROBOTS_DIR
#error "HM_SIM_ROBOTS_DIR must be defined by the build"
#endif

namespace hm {
namespace sim {
namespace {

using geo::kDegToRad;

/// Reads keys of one YAML mapping, remembering which were used so unknown keys are reported.
class Section {
 public:
  Section(const YAML::Node& node, const std::string& path, const std::string& prefix)
      : node_(node), path_(path), prefix_(prefix) {
    if (node_ && !node_.IsNull() && !node_.IsMap())
      throw SimError(path_, "bad value for '" + prefix_ + "': expected a mapping");
  }
  bool has(const char* key) const { return node_.IsMap() && node_[key]; }
  double num(const char* key, double def, double lo, double hi) {
    used_.insert(key);
    if (!has(key)) return def;
    return number(node_[key], key, lo, hi);
  }
  double num_required(const char* key, double lo, double hi) {
    used_.insert(key);
    if (!has(key)) throw SimError(path_, "missing key '" + full(key) + "'");
    return number(node_[key], key, lo, hi);
  }
  bool flag(const char* key, bool def) {
    used_.insert(key);
    if (!has(key)) return def;
    try {
      return node_[key].as<bool>();
    } catch (const YAML::Exception&) {
      throw SimError(path_, "bad value for '" + full(key) + "': expected true or false");
    }
  }
  std::string str(const char* key, const std::string& def) {
    used_.insert(key);
    if (!has(key)) return def;
    if (!node_[key].IsScalar())
      throw SimError(path_, "bad value for '" + full(key) + "': expected a string");
    return node_[key].as<std::string>();
  }
  /// A list of [a, b, c] rows of n numbers each.
  std::vector<std::vector<double>> rows(const char* key, size_t n, const char* shape) {
    used_.insert(key);
    std::vector<std::vector<double>> out;
    if (!has(key)) return out;
    const YAML::Node l = node_[key];
    if (!l.IsSequence())
      throw SimError(path_, "bad value for '" + full(key) + "': expected " + shape);
    for (const YAML::Node& r : l) {
      if (!r.IsSequence() || r.size() != n)
        throw SimError(path_, "bad value for '" + full(key) + "': expected " + shape);
      std::vector<double> v;
      for (size_t i = 0; i < n; ++i) v.push_back(number(r[i], key, -1e9, 1e9));
      out.push_back(v);
    }
    return out;
  }
  YAML::Node child(const char* key) {
    used_.insert(key);
    return has(key) ? node_[key] : YAML::Node();
  }
  std::string full(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }
  /// Report the first key that no reader asked for.
  void check_unknown() const {
    if (!node_.IsMap()) return;
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar())  // e.g. "? [a, b] : 1": a key YAML allows but no name
        throw SimError(path_,
                       "bad key in " +
                           (prefix_.empty() ? std::string("the top level") : "'" + prefix_ + "'") +
                           ": expected a name");
      const std::string k = kv.first.Scalar();
      if (used_.count(k) == 0) throw SimError(path_, "unknown key '" + full(k) + "'");
    }
  }

 private:
  double number(const YAML::Node& n, const std::string& key, double lo, double hi) const {
    double v = 0.0;
    try {
      if (!n.IsScalar()) throw YAML::Exception(YAML::Mark(), "not a scalar");
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      throw SimError(path_, "bad value for '" + full(key) + "': expected a number");
    }
    if (!std::isfinite(v) || v < lo || v > hi) {
      std::ostringstream s;
      s << "bad value for '" << full(key) << "': " << n.as<std::string>() << " is outside [" << lo
        << ", " << hi << "]";
      throw SimError(path_, s.str());
    }
    return v;
  }

  YAML::Node node_;
  std::string path_;
  std::string prefix_;
  std::set<std::string> used_;
};

}  // namespace

std::vector<std::string> robot_preset_names() {
  return {"thesis", "thesis_ideal", "handyboard", "handyboard_ideal"};
}

std::string default_robots_dir() {
  return HM_SIM_ROBOTS_DIR;
}

RobotConfig load_robot_config(const std::string& path) {
  {
    std::ifstream probe(path);
    if (!probe) throw SimError(path, "cannot open file");
  }
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw SimError(path, "bad YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ")");
  }
  if (!doc.IsMap()) throw SimError(path, "bad YAML: expected a mapping of keys");
  RobotConfig rc;
  Section top(doc, path, "");
  rc.name = top.str("name", "");
  if (rc.name.empty()) throw SimError(path, "missing key 'name'");

  {
    if (!top.has("drive")) throw SimError(path, "missing key 'drive'");
    Section d(top.child("drive"), path, "drive");
    DriveConfig& c = rc.drive;
    c.wheel_diameter_m = d.num_required("wheel_diameter_m", 1e-3, 1.0);
    c.base_width_m = d.num_required("base_width_m", 1e-2, 2.0);
    c.robot_radius_m = d.num_required("robot_radius_m", 1e-2, 2.0);
    c.counts_per_rev = d.num_required("counts_per_rev", 1.0, 1e6);
    c.encoder_on_motor_shaft = d.flag("encoder_on_motor_shaft", false);
    c.gear_ratio = d.num("gear_ratio", 1.0, 1e-3, 1e4);
    c.max_motor_rpm = d.num_required("max_motor_rpm", 1.0, 1e6);
    c.motor_tau_s = d.num("motor_tau_s", c.motor_tau_s, 0.0, 10.0);
    const std::string enc = d.str("encoder", "quadrature");
    if (enc == "quadrature") {
      c.encoder = EncoderType::Quadrature;
    } else if (enc == "single") {
      c.encoder = EncoderType::SingleChannel;
    } else {
      throw SimError(
          path, "bad value for 'drive.encoder': expected quadrature or single, got '" + enc + "'");
    }
    c.left_diameter_error = d.num("left_diameter_error", 0.0, -0.5, 0.5);
    c.right_diameter_error = d.num("right_diameter_error", 0.0, -0.5, 0.5);
    c.base_width_error = d.num("base_width_error", 0.0, -0.5, 0.5);
    c.slip_sigma_sqrt_m = d.num("slip_sigma_sqrt_m", 0.0, 0.0, 1.0);
    d.check_unknown();
  }
  {
    Section s(top.child("sonar"), path, "sonar");
    SonarConfig& c = rc.sonar;
    c.cone_full_deg = s.num("cone_full_deg", c.cone_full_deg, 0.0, 180.0);
    c.rays = static_cast<int>(s.num("rays", c.rays, 1, 1000));
    c.critical_angle_deg = s.num("critical_angle_deg", c.critical_angle_deg, 0.0, 90.0);
    c.noise_frac = s.num("noise_frac", c.noise_frac, 0.0, 1.0);
    c.min_range_m = s.num("min_range_m", c.min_range_m, 0.0, 100.0);
    c.max_range_m = s.num("max_range_m", c.max_range_m, 0.0, 100.0);
    if (c.max_range_m <= c.min_range_m)
      throw SimError(path, "bad value for 'sonar.max_range_m': not above sonar.min_range_m");
    c.temperature_c = s.num("temperature_c", c.temperature_c, -50.0, 60.0);
    c.timeout_us = static_cast<uint32_t>(s.num("timeout_us", c.timeout_us, 1.0, 1e6));
    c.crosstalk = s.flag("crosstalk", c.crosstalk);
    c.crosstalk_window_us =
        static_cast<uint32_t>(s.num("crosstalk_window_us", c.crosstalk_window_us, 0.0, 1e7));
    c.crosstalk_max_sep_deg = s.num("crosstalk_max_sep_deg", c.crosstalk_max_sep_deg, 0.0, 180.0);
    c.normal_window_cells =
        static_cast<int>(s.num("normal_window_cells", c.normal_window_cells, 1, 20));
    for (const auto& r : s.rows("mounts", 3, "[[x_m, y_m, yaw_deg], ...]"))
      rc.sonars.push_back(SonarMount{r[0], r[1], r[2] * kDegToRad, false});
    for (const auto& r : s.rows("servo_mounts", 3, "[[x_m, y_m, yaw_deg], ...]"))
      rc.sonars.push_back(SonarMount{r[0], r[1], r[2] * kDegToRad, true});
    if (rc.sonars.empty()) throw SimError(path, "missing key 'sonar.mounts'");
    s.check_unknown();
  }
  if (top.has("servo")) {
    Section s(top.child("servo"), path, "servo");
    rc.has_servo = true;
    rc.servo.min_deg = s.num("min_deg", rc.servo.min_deg, -180.0, 180.0);
    rc.servo.max_deg = s.num("max_deg", rc.servo.max_deg, -180.0, 180.0);
    rc.servo.slew_deg_s = s.num("slew_deg_s", rc.servo.slew_deg_s, 1.0, 1e5);
    s.check_unknown();
  }
  for (const SonarMount& m : rc.sonars)
    if (m.on_servo && !rc.has_servo)
      throw SimError(path, "missing key 'servo' (sonar.servo_mounts needs it)");
  if (top.has("imu")) {
    Section s(top.child("imu"), path, "imu");
    rc.has_imu = true;
    ImuConfig& c = rc.imu;
    c.gyro_rate_hz = s.num("gyro_rate_hz", c.gyro_rate_hz, 0.1, 1e5);
    c.accel_rate_hz = s.num("accel_rate_hz", c.accel_rate_hz, 0.1, 1e5);
    c.mag_rate_hz = s.num("mag_rate_hz", c.mag_rate_hz, 0.1, 1e5);
    c.gyro_bias_sigma_rad_s = s.num("gyro_bias_sigma_rad_s", c.gyro_bias_sigma_rad_s, 0.0, 10.0);
    c.gyro_bias_rw_rad_s_sqrt_s =
        s.num("gyro_bias_rw_rad_s_sqrt_s", c.gyro_bias_rw_rad_s_sqrt_s, 0.0, 10.0);
    c.gyro_noise_rad_s = s.num("gyro_noise_rad_s", c.gyro_noise_rad_s, 0.0, 10.0);
    c.accel_bias_sigma_m_s2 = s.num("accel_bias_sigma_m_s2", c.accel_bias_sigma_m_s2, 0.0, 100.0);
    c.accel_noise_m_s2 = s.num("accel_noise_m_s2", c.accel_noise_m_s2, 0.0, 100.0);
    c.mag_noise_ut = s.num("mag_noise_ut", c.mag_noise_ut, 0.0, 1000.0);
    c.earth_horizontal_ut = s.num("earth_horizontal_ut", c.earth_horizontal_ut, 0.0, 1000.0);
    c.earth_vertical_ut = s.num("earth_vertical_ut", c.earth_vertical_ut, -1000.0, 1000.0);
    c.north_rad = s.num("north_deg", c.north_rad / kDegToRad, -360.0, 360.0) * kDegToRad;
    c.disturbance_sources =
        static_cast<int>(s.num("disturbance_sources", c.disturbance_sources, 0, 1000));
    c.disturbance_ut = s.num("disturbance_ut", c.disturbance_ut, 0.0, 1000.0);
    c.disturbance_scale_m = s.num("disturbance_scale_m", c.disturbance_scale_m, 0.01, 100.0);
    s.check_unknown();
  }
  if (top.has("light")) {
    Section s(top.child("light"), path, "light");
    LightSensorConfig& c = rc.light;
    c.ambient_lux = s.num("ambient_lux", c.ambient_lux, 0.0, 1e6);
    c.fov_half_deg = s.num("fov_half_deg", c.fov_half_deg, 0.0, 180.0);
    c.noise_frac = s.num("noise_frac", c.noise_frac, 0.0, 1.0);
    c.lux_full_scale = s.num("lux_full_scale", c.lux_full_scale, 1e-3, 1e7);
    c.adc_max = static_cast<uint16_t>(s.num("adc_max", c.adc_max, 1, 65535));
    c.inverted = s.flag("inverted", c.inverted);
    for (const auto& r : s.rows("mounts", 3, "[[x_m, y_m, yaw_deg], ...]"))
      rc.light_sensors.push_back(SensorMount{r[0], r[1], r[2] * kDegToRad});
    s.check_unknown();
  }
  if (top.has("ground")) {
    Section s(top.child("ground"), path, "ground");
    GroundSensorConfig& c = rc.ground;
    c.floor_reflectance = s.num("floor_reflectance", c.floor_reflectance, 0.0, 1.0);
    c.tape_reflectance = s.num("tape_reflectance", c.tape_reflectance, 0.0, 1.0);
    c.noise = s.num("noise", c.noise, 0.0, 1.0);
    c.adc_max = static_cast<uint16_t>(s.num("adc_max", c.adc_max, 1, 65535));
    for (const auto& r : s.rows("mounts", 2, "[[x_m, y_m], ...]"))
      rc.ground_sensors.push_back(SensorMount{r[0], r[1], 0.0});
    s.check_unknown();
  }
  top.check_unknown();
  return rc;
}

RobotConfig load_robot(const std::string& name_or_path, const std::string& robots_dir) {
  const bool is_path =
      name_or_path.find('/') != std::string::npos ||
      (name_or_path.size() > 5 && name_or_path.compare(name_or_path.size() - 5, 5, ".yaml") == 0);
  if (is_path) return load_robot_config(name_or_path);
  for (const std::string& p : robot_preset_names())
    if (p == name_or_path) return load_robot_config(robots_dir + "/" + p + ".yaml");
  std::string known;
  for (const std::string& p : robot_preset_names()) known += (known.empty() ? "" : ", ") + p;
  throw SimError(name_or_path, "unknown robot preset (known: " + known + ")");
}

SimRobot::SimRobot(const RobotConfig& cfg, const World& world, const Pose2& start, uint64_t seed)
    : config(cfg),
      body(cfg.drive, world, start, Rng(seed).stream(1)),
      sonars(cfg.sonar, cfg.sonars, Rng(seed).stream(2)),
      servo(cfg.servo) {
  const Rng root(seed);
  if (cfg.has_imu) imu = std::make_unique<Imu>(cfg.imu, world, root.stream(3));
  for (size_t i = 0; i < cfg.light_sensors.size(); ++i)
    lights.emplace_back(cfg.light, cfg.light_sensors[i], root.stream(100 + i));
  for (size_t i = 0; i < cfg.ground_sensors.size(); ++i)
    grounds.emplace_back(cfg.ground, cfg.ground_sensors[i], root.stream(200 + i));
}

void SimRobot::step(uint64_t dt_us) {
  body.step(dt_us);
  servo.step(dt_us);
}

ImuTruth SimRobot::truth() const {
  ImuTruth t;
  t.pose = body.pose();
  t.v_m_s = body.v_m_s();
  t.omega_rad_s = body.omega_rad_s();
  t.a_forward_m_s2 = body.a_forward_m_s2();
  return t;
}

}  // namespace sim
}  // namespace hm
