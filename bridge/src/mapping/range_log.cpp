/// @file
/// Range logs: reader and replay (format in docs/log-format.md).
#include "hm/bridge/mapping/range_log.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

namespace hm::mapping {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

/// A finite number from all of text; false on anything else.
bool parse_number(const std::string& text, double& v) {
  const std::string t = trim(text);
  if (t.empty()) return false;
  char* end = nullptr;
  errno = 0;
  v = std::strtod(t.c_str(), &end);
  return errno == 0 && end == t.c_str() + t.size() && std::isfinite(v);
}

}  // namespace

bool read_range_log(const std::string& path, RangeLog& out, std::string& error) {
  out = RangeLog{};
  std::ifstream in(path);
  if (!in) {
    error = path + ": cannot open";
    return false;
  }
  RangeLog log;
  auto fail = [&](size_t line, const std::string& what) {
    error = path + ":" + std::to_string(line) + ": " + what;
    return false;
  };
  std::string line;
  size_t n = 0;
  bool have_columns = false;
  size_t fields = 0;               // per data row
  std::vector<size_t> swept_cols;  // sonar index of each pan column
  while (std::getline(in, line)) {
    ++n;
    line = trim(line);
    if (n == 1) {
      if (line != "# handymap-log 1")
        return fail(n,
                    "not a HandyMap range log (first line "
                    "must be '# handymap-log 1')");
      continue;
    }
    if (line.empty()) continue;
    if (line[0] == '#') {
      std::istringstream h(line.substr(1));
      std::string key;
      h >> key;
      if (key == "source") {
        std::getline(h, log.source);
        log.source = trim(log.source);
      } else if (key == "sonar") {
        std::string rest;
        std::getline(h, rest);
        std::istringstream f(rest);
        double x = 0, y = 0, yaw_deg = 0, cone_deg = 0;
        std::string flag;
        std::string extra;
        const bool ok = bool(f >> x >> y >> yaw_deg >> cone_deg);
        if (ok && (f >> flag) && flag != "swept") flag = "?";
        if (!ok || flag == "?" || (f >> extra) || !(cone_deg > 0.0) || !(cone_deg < 180.0)) {
          return fail(n,
                      "sonar line needs: x_m y_m yaw_deg cone_full_deg [swept] (0 < cone < "
                      "180)");
        }
        log.swept.push_back(flag == "swept");
        if (have_columns) return fail(n, "sonar lines must come before the column line");
        SonarMount m;
        m.x_m = x;
        m.y_m = y;
        m.theta_rad = yaw_deg * geo::kDegToRad;
        m.half_angle_rad = 0.5 * cone_deg * geo::kDegToRad;
        log.mounts.push_back(m);
      } else if (key == "range") {
        double lo = 0, hi = 0;
        std::string extra;
        if (!(h >> lo >> hi) || (h >> extra) || !(lo >= 0.0) || !(hi > lo)) {
          return fail(n, "range line needs: min_m max_m (0 <= min < max)");
        }
        log.min_range_m = lo;
        log.max_range_m = hi;
      }  // other comments are kept out of the data
      continue;
    }
    if (!have_columns) {
      // The column line: t_s,x_m,y_m,theta_rad,r0_m,...
      const std::vector<std::string> cols = split(line, ',');
      if (log.mounts.empty()) return fail(n, "no '# sonar' line before the columns");
      for (size_t s = 0; s < log.mounts.size(); ++s) {
        if (log.swept[s]) swept_cols.push_back(s);
      }
      fields = 4 + log.mounts.size() + swept_cols.size();
      // Optional after them: gyro_z_rad_s, then enc_l,enc_r (docs/log-format.md).
      if (cols.size() > fields && trim(cols[fields]) == "gyro_z_rad_s") {
        log.has_gyro = true;
        if (cols.size() == fields + 3 && trim(cols[fields + 1]) == "enc_l" &&
            trim(cols[fields + 2]) == "enc_r") {
          log.has_counts = true;
        }
      }
      fields += (log.has_gyro ? 1u : 0u) + (log.has_counts ? 2u : 0u);
      bool names_ok = cols.size() == fields && trim(cols[0]) == "t_s" && trim(cols[1]) == "x_m" &&
                      trim(cols[2]) == "y_m" && trim(cols[3]) == "theta_rad";
      for (size_t k = 0; names_ok && k < swept_cols.size(); ++k) {
        names_ok =
            trim(cols[4 + log.mounts.size() + k]) == "pan" + std::to_string(swept_cols[k]) + "_deg";
      }
      if (!names_ok) {
        return fail(n, "column line must be t_s,x_m,y_m,theta_rad, one r<i>_m per sonar (" +
                           std::to_string(log.mounts.size()) +
                           ") and one pan<i>_deg per swept sonar (" +
                           std::to_string(swept_cols.size()) +
                           "), optionally gyro_z_rad_s and then enc_l,enc_r");
      }
      have_columns = true;
      continue;
    }
    const std::vector<std::string> cells = split(line, ',');
    if (cells.size() != fields) {
      return fail(
          n, "expected " + std::to_string(fields) + " fields, got " + std::to_string(cells.size()));
    }
    RangeLogRow row;
    double v[4];
    for (int i = 0; i < 4; ++i) {
      if (!parse_number(cells[size_t(i)], v[i])) {
        return fail(n, "field " + std::to_string(i + 1) + " ('" + trim(cells[size_t(i)]) +
                           "') is not a number");
      }
    }
    row.t_s = v[0];
    row.pose = Pose2{v[1], v[2], v[3]};
    if (!log.rows.empty() && row.t_s < log.rows.back().t_s) {
      return fail(n, "time goes backwards");
    }
    for (size_t s = 0; s < log.mounts.size(); ++s) {
      const std::string t = trim(cells[4 + s]);
      double r = kNaN;
      if (!t.empty() && t != "nan" && (!parse_number(t, r) || r < 0.0)) {
        return fail(n, "range of sonar " + std::to_string(s) + " ('" + t +
                           "') is not a number >= 0, 'nan' or empty (no echo)");
      }
      row.range_m.push_back(r);
    }
    for (size_t k = 0; k < swept_cols.size(); ++k) {
      const size_t c = 4 + log.mounts.size() + k;
      double pan = 0.0;
      if (!parse_number(cells[c], pan)) {
        return fail(n, "pan of sonar " + std::to_string(swept_cols[k]) + " ('" + trim(cells[c]) +
                           "') is not a number");
      }
      row.pan_rad.push_back(pan * geo::kDegToRad);
    }
    size_t c = 4 + log.mounts.size() + swept_cols.size();
    if (log.has_gyro && !parse_number(cells[c++], row.gyro_z_rad_s)) {
      return fail(n, "gyro_z_rad_s ('" + trim(cells[c - 1]) + "') is not a number");
    }
    for (int w = 0; log.has_counts && w < 2; ++w) {
      double v_counts = 0.0;
      if (!parse_number(cells[c], v_counts) || v_counts != std::floor(v_counts) ||
          std::fabs(v_counts) > 9.0e15) {  // beyond 2^53 a double holds no whole number exactly
        return fail(n, std::string(w == 0 ? "enc_l" : "enc_r") + " ('" + trim(cells[c]) +
                           "') is not a whole number");
      }
      (w == 0 ? row.enc_left_counts : row.enc_right_counts) = static_cast<int64_t>(v_counts);
      ++c;
    }
    log.rows.push_back(std::move(row));
  }
  if (n == 0) return fail(1, "empty file");
  if (!have_columns) return fail(n, "no column line");
  out = std::move(log);
  return true;
}

MapConfig range_log_map_config(const RangeLog& log, double resolution_m) {
  MapConfig cfg;
  cfg.resolution_m = resolution_m;
  cfg.sonar.min_range_m = log.min_range_m;
  cfg.sonar.max_range_m = log.max_range_m;
  return cfg;
}

RangeLogReplayStats replay_range_log(const RangeLog& log, GlobalMap& map,
                                     const std::vector<Pose2>* poses) {
  RangeLogReplayStats st;
  if (log.rows.empty()) return st;
  if (poses != nullptr && poses->size() != log.rows.size()) poses = nullptr;
  const auto pose_of = [&](size_t k) { return poses != nullptr ? (*poses)[k] : log.rows[k].pose; };
  const Pose2 origin = pose_of(0);
  Pose2 prev;
  for (size_t k = 0; k < log.rows.size(); ++k) {
    const RangeLogRow& row = log.rows[k];
    const Pose2 pose = geo::relative(origin, pose_of(k));
    if (k > 0) st.path_m += std::hypot(pose.x_m - prev.x_m, pose.y_m - prev.y_m);
    prev = pose;
    st.trajectory.push_back(Point2{pose.x_m, pose.y_m});
    ++st.rows;
    size_t pan_k = 0;
    for (size_t s = 0; s < log.mounts.size(); ++s) {
      SonarMount mount = log.mounts[s];
      if (log.swept[s]) mount.theta_rad += row.pan_rad[pan_k++];
      const double r = row.range_m[s];
      const bool echo = std::isfinite(r) && r <= log.max_range_m;
      if (echo && r < log.min_range_m) {
        ++st.too_short;
        continue;
      }
      map.integrate_sonar(make_reading(pose, mount, echo ? r : 0.0, echo));
      ++st.readings;
      st.echoes += echo ? 1 : 0;
      st.no_echoes += echo ? 0 : 1;
    }
  }
  return st;
}

nlohmann::ordered_json range_log_report(const std::string& path, const RangeLog& log,
                                        const RangeLogReplayStats& st, const GlobalMap& map) {
  nlohmann::ordered_json rep;
  rep["mode"] = "replay-log";
  rep["log"] = path;
  rep["source"] = log.source;
  rep["frame"] = "the first pose of the log (REP-105 style: map origin = start pose)";
  rep["cell_mm"] = std::round(map.resolution_m() * 1e6) / 1e3;  // whole micrometres
  rep["sonars"] = log.mounts.size();
  rep["rows"] = st.rows;
  rep["duration_s"] = log.rows.empty() ? 0.0 : log.rows.back().t_s - log.rows.front().t_s;
  rep["path_m"] = st.path_m;
  rep["end_from_start_m"] =
      st.trajectory.empty() ? 0.0 : std::hypot(st.trajectory.back().x_m, st.trajectory.back().y_m);
  rep["readings"] = st.readings;
  rep["echoes"] = st.echoes;
  rep["no_echoes"] = st.no_echoes;
  rep["too_short"] = st.too_short;
  rep["range_limits_m"] = {log.min_range_m, log.max_range_m};
  int64_t known = 0;
  int64_t occupied = 0;
  const ClassGridView v = map.class_view();
  for (size_t i = 0; i < size_t(v.width) * size_t(v.height); ++i) {
    known += v.cells[i] != static_cast<uint8_t>(CellClass::Unknown) ? 1 : 0;
    occupied += v.cells[i] == static_cast<uint8_t>(CellClass::Occupied) ? 1 : 0;
  }
  rep["known_cells"] = known;
  rep["occupied_cells"] = occupied;
  return rep;
}

}  // namespace hm::mapping
