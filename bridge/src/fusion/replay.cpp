// CSV IMU replay (HandyMap and robot_localization formats), odometry CSV, replay driver.
#include "hm/bridge/fusion/replay.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace hm::fusion {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  for (auto& f : out) {
    while (!f.empty() && (f.back() == '\r' || f.back() == ' ')) f.pop_back();
    while (!f.empty() && f.front() == ' ') f.erase(f.begin());
  }
  return out;
}

/// Parses a whole field as a double; empty gives NaN with ok = true; garbage gives ok = false.
double parse(const std::string& s, bool& ok) {
  if (s.empty()) return kNaN;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0') ok = false;
  return v;
}

/// A CSV file read into a header index and rows of fields.
struct Table {
  std::map<std::string, size_t> column;
  std::vector<std::vector<std::string>> rows;
  bool has(const char* name) const { return column.count(name) != 0; }
};

Status read_table(const std::string& path, Table& t, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    const int e = errno;
    error = "cannot open " + path + ": " + std::strerror(e);
    return Status::Invalid;
  }
  std::string line;
  if (!std::getline(in, line)) {
    error = path + ": empty file (no header line)";
    return Status::Invalid;
  }
  const std::vector<std::string> header = split_csv(line);
  for (size_t i = 0; i < header.size(); ++i) t.column[header[i]] = i;
  size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    std::vector<std::string> f = split_csv(line);
    if (f.size() != header.size()) {
      error = path + ":" + std::to_string(line_no) + ": " + std::to_string(f.size()) +
              " fields, header has " + std::to_string(header.size());
      return Status::BadLength;
    }
    t.rows.push_back(std::move(f));
  }
  return Status::Ok;
}

/// Numeric accessor for one row; records the first bad field.
struct Row {
  const Table& t;
  const std::vector<std::string>& f;
  bool ok = true;
  double operator()(const char* name) {
    auto it = t.column.find(name);
    if (it == t.column.end()) return kNaN;
    return parse(f[it->second], ok);
  }
};

Status missing_column(const std::string& path, const char* name, std::string& error) {
  error = path + ": header has no column '" + name + "'";
  return Status::Invalid;
}

Status bad_row(const std::string& path, size_t row, std::string& error) {
  error = path + ":" + std::to_string(row + 2) + ": non-numeric field";
  return Status::BadLength;
}

/// Variance of the base z component of a chip-frame vector with diagonal covariance var.
double base_z_var(const Eigen::Matrix3d& R, const Eigen::Vector3d& var) {
  return R.row(2).cwiseAbs2().dot(var);
}

}  // namespace

Status CsvImuReplay::open(const std::string& path, const ImuMount& mount) {
  samples_.clear();
  next_ = 0;
  error_.clear();
  Table t;
  const Status st = read_table(path, t, error_);
  if (st != Status::Ok) return st;
  const bool rl = t.has("stamp") && t.has("qw") && t.has("wz") && t.has("ax");
  format_ = rl ? Format::RobotLocalization : Format::HandyMap;
  if (!rl) {
    for (const char* c : {"time_s", "gyro_z_rad_s"}) {
      if (!t.has(c)) return missing_column(path, c, error_);
    }
  }
  const Eigen::Matrix3d& R = mount.base_from_imu;
  const Eigen::Quaterniond q_imu_base(R.transpose());
  samples_.reserve(t.rows.size());
  for (size_t i = 0; i < t.rows.size(); ++i) {
    Row r{t, t.rows[i]};
    ImuSample s;
    if (rl) {
      s.time_s = r("stamp");
      const Eigen::Vector3d w(r("wx"), r("wy"), r("wz"));
      const Eigen::Vector3d a(r("ax"), r("ay"), r("az"));
      const Eigen::Quaterniond q_world_imu(r("qw"), r("qx"), r("qy"), r("qz"));
      const Eigen::Vector3d wb = R * w;
      const Eigen::Vector3d ab = R * a;
      s.gyro_z_rad_s = wb.z();
      s.accel_x_m_s2 = ab.x();
      s.accel_y_m_s2 = ab.y();
      const Eigen::Vector3d gyro_var(r("gyro_var_x"), r("gyro_var_y"), r("gyro_var_z"));
      const Eigen::Vector3d orient_var(r("orient_var_x"), r("orient_var_y"), r("orient_var_z"));
      s.gyro_var_rad2_s2 = gyro_var.allFinite() ? base_z_var(R, gyro_var) : 0.0;
      s.heading_var_rad2 = orient_var.allFinite() ? base_z_var(R, orient_var) : 0.0;
      if (q_world_imu.coeffs().allFinite() && q_world_imu.norm() > 0.5) {
        s.has_orientation = true;
        s.orientation_world_base = (q_world_imu.normalized() * q_imu_base).normalized();
      }
    } else {
      s.time_s = r("time_s");
      s.gyro_z_rad_s = r("gyro_z_rad_s");
      const double ax = r("accel_x_m_s2");
      const double ay = r("accel_y_m_s2");
      s.accel_x_m_s2 = std::isfinite(ax) ? ax : 0.0;
      s.accel_y_m_s2 = std::isfinite(ay) ? ay : 0.0;
      const double mx = r("mag_x_ut");
      const double my = r("mag_y_ut");
      s.has_mag = std::isfinite(mx) && std::isfinite(my);
      if (s.has_mag) {
        s.mag_x_ut = mx;
        s.mag_y_ut = my;
      }
    }
    if (!r.ok || !std::isfinite(s.time_s) || !std::isfinite(s.gyro_z_rad_s)) {
      samples_.clear();
      return bad_row(path, i, error_);
    }
    samples_.push_back(s);
  }
  return Status::Ok;
}

Status CsvImuReplay::next(ImuSample& out) {
  if (next_ >= samples_.size()) return Status::Empty;
  out = samples_[next_++];
  return Status::Ok;
}

Status load_odom_csv(const std::string& path, std::vector<OdomSample>& out, std::string& error) {
  out.clear();
  Table t;
  const Status st = read_table(path, t, error);
  if (st != Status::Ok) return st;
  for (const char* c : {"stamp", "x", "y", "qx", "qy", "qz", "qw", "vx", "wz"}) {
    if (!t.has(c)) return missing_column(path, c, error);
  }
  out.reserve(t.rows.size());
  for (size_t i = 0; i < t.rows.size(); ++i) {
    Row r{t, t.rows[i]};
    OdomSample o;
    o.time_s = r("stamp");
    o.x_m = r("x");
    o.y_m = r("y");
    const Eigen::Quaterniond q(r("qw"), r("qx"), r("qy"), r("qz"));
    o.vx_m_s = r("vx");
    o.wz_rad_s = r("wz");
    if (!r.ok || !std::isfinite(o.time_s) || !std::isfinite(o.vx_m_s) ||
        !std::isfinite(o.wz_rad_s) || !q.coeffs().allFinite()) {
      out.clear();
      return bad_row(path, i, error);
    }
    o.yaw_rad = yaw_rad(q.normalized());
    out.push_back(o);
  }
  return Status::Ok;
}

Status replay_odom_imu(const std::vector<OdomSample>& odom, ImuSource& imu,
                       const ReplayOptions& options, ReplayResult& result, std::string& error) {
  result = ReplayResult{};
  if (odom.size() < 2) {
    error = "replay: fewer than two odometry samples";
    return Status::Empty;
  }
  // Pull the first IMU sample and skip everything older than the first odometry stamp,
  // remembering the latest attitude for the initial heading.
  ImuSample pending;
  bool have_pending = false;
  bool have_attitude = false;
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();
  double attitude_var_rad2 = options.heading_var_rad2;
  auto pull = [&]() -> Status {
    const Status s = imu.next(pending);
    have_pending = (s == Status::Ok);
    if (s != Status::Ok && s != Status::Empty) error = imu.last_error();
    return (s == Status::Empty) ? Status::Ok : s;
  };
  Status st = pull();
  if (st != Status::Ok) return st;
  while (have_pending && pending.time_s <= odom.front().time_s) {
    if (pending.has_orientation) {
      have_attitude = true;
      attitude = pending.orientation_world_base;
      if (pending.heading_var_rad2 > 0.0) attitude_var_rad2 = pending.heading_var_rad2;
    }
    ++result.imu_samples;
    if ((st = pull()) != Status::Ok) return st;
  }
  Ekf ekf(options.ekf);
  Ekf::Vec s0 = Ekf::Vec::Zero();
  Ekf::Mat P0 = Ekf::Mat::Zero();
  P0.diagonal() << 1e-6, 1e-6, 10.0, 1.0, 1.0, options.bias_var_rad2_s2;
  if (have_attitude) {
    s0(kTheta) = yaw_rad(attitude);
    P0(kTheta, kTheta) = attitude_var_rad2;
  }
  ekf.reset(odom.front().time_s, s0, P0);

  for (size_t k = 1; k < odom.size(); ++k) {
    const OdomSample& a = odom[k - 1];
    const OdomSample& b = odom[k];
    const double dt_s = b.time_s - a.time_s;
    if (!(dt_s > 0.0)) continue;
    double ds_m = 0.5 * (a.vx_m_s + b.vx_m_s) * dt_s;
    if (options.project_on_slope && have_attitude) ds_m *= horizontal_fraction(attitude);
    const double dtheta_rad = 0.5 * (a.wz_rad_s + b.wz_rad_s) * dt_s;
    ekf.predict(b.time_s, ds_m, dtheta_rad);
    while (have_pending && pending.time_s <= b.time_s) {
      ++result.imu_samples;
      if (options.fuse_gyro) {
        const double var =
            pending.gyro_var_rad2_s2 > 0.0 ? pending.gyro_var_rad2_s2 : options.gyro_var_rad2_s2;
        ekf.update_gyro(pending.time_s, pending.gyro_z_rad_s, var);
      }
      if (pending.has_orientation) {
        have_attitude = true;
        attitude = pending.orientation_world_base;
        if (options.fuse_imu_heading) {
          const double var =
              pending.heading_var_rad2 > 0.0 ? pending.heading_var_rad2 : options.heading_var_rad2;
          ekf.update_heading(pending.time_s, yaw_rad(attitude), var);
        }
      }
      if ((st = pull()) != Status::Ok) return st;
    }
  }
  result.x_m = ekf.x_m();
  result.y_m = ekf.y_m();
  result.theta_rad = ekf.theta_rad();
  result.gyro_bias_rad_s = ekf.gyro_bias_rad_s();
  result.odom_end_x_m = odom.back().x_m;
  result.odom_end_y_m = odom.back().y_m;
  result.odom_samples = odom.size();
  for (int i = 0; i < kMeasKinds; ++i)
    result.counters[static_cast<size_t>(i)] = ekf.counters(static_cast<Meas>(i));
  return Status::Ok;
}

}  // namespace hm::fusion

// Rationale. Odometry messages carry velocities at their stamps, so the increment over one
// interval is the trapezoid of the two ends. IMU samples are buffered until the odometry
// message that closes their interval has been predicted, then fused with a positive lag: the
// state's omega is then the rate of the very interval the gyro sampled, and the heading model
// retrodicts theta by omega * lag. On a slope the wheels' forward distance is longer than its
// planar projection; multiplying by cos(pitch) from the IMU attitude keeps the planar filter
// honest (test2 climbs about 0.7 m). The CSV exports' quaternions are imu_link in the world,
// so base_link's attitude is q_world_imu * q_imu_base.
