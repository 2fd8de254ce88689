/// @file
/// Pseudo-scan gathering and the compact reading format (pseudo_scan.hpp).
#include "hm/bridge/slam/pseudo_scan.hpp"

#include <algorithm>
#include <cmath>

namespace hm::slam {
namespace {

int16_t mm16(double m) {
  return static_cast<int16_t>(std::clamp<int32_t>(geo::mm_of_m(m), -32768, 32767));
}

}  // namespace

Pose2 sensor_pose(const StoredReading& r) {
  return Pose2{r.x_mm / 1000.0, r.y_mm / 1000.0, geo::rad_of_bam(r.heading_bam)};
}

mapping::SonarReading world_reading(const Pose2& anchor, const StoredReading& r) {
  const Pose2 s = geo::compose(anchor, sensor_pose(r));
  mapping::SonarReading w;
  w.x_m = s.x_m;
  w.y_m = s.y_m;
  w.theta_rad = s.theta_rad;
  w.echo = r.range_mm != 0;
  w.range_m = r.range_mm / 1000.0;
  w.half_angle_rad = r.half_angle_e4_rad * 1e-4;
  return w;
}

size_t PseudoScan::echoes() const {
  return size_t(std::count_if(readings.begin(), readings.end(),
                              [](const StoredReading& r) { return r.range_mm != 0; }));
}

Pose2 moved_with(const Pose2& before, const Pose2& after, const Pose2& p) {
  return geo::compose(after, geo::relative(before, p));
}

void ScanWindow::add(double t_s, const Pose2& robot, const std::vector<mapping::SonarMount>& mounts,
                     const mapping::RangeReading* readings, size_t n) {
  if (batches_ == 0) {
    first_s_ = t_s;
  } else {
    path_m_ += geo::distance_m(last_robot_, robot);
    turn_rad_ += std::fabs(geo::wrap_rad(robot.theta_rad - last_robot_.theta_rad));
  }
  last_robot_ = robot;
  last_s_ = t_s;
  ++batches_;
  for (size_t i = 0; i < n; ++i) {
    const mapping::RangeReading& r = readings[i];
    if (r.sensor_index >= mounts.size()) continue;
    const mapping::SonarMount& m = mounts[r.sensor_index];
    const Pose2 s = geo::compose(robot, Pose2{m.x_m, m.y_m, m.theta_rad});
    raw_.push_back(Raw{s, r.range_m, m.half_angle_rad, r.echo});
  }
}

bool ScanWindow::full() const {
  if (batches_ == 0) return false;
  return path_m_ >= cfg_.path_m || turn_rad_ >= cfg_.turn_rad || last_s_ - first_s_ >= cfg_.max_s ||
         raw_.size() >= cfg_.max_readings;
}

PseudoScan ScanWindow::take() {
  PseudoScan p;
  p.time_s = last_s_;
  p.anchor = last_robot_;
  p.path_m = path_m_;
  p.turn_rad = turn_rad_;
  p.duration_s = last_s_ - first_s_;
  p.batches = batches_;
  p.readings.reserve(raw_.size());
  for (const Raw& r : raw_) {
    const Pose2 rel = geo::relative(last_robot_, r.sensor);
    StoredReading s;
    s.x_mm = mm16(rel.x_m);
    s.y_mm = mm16(rel.y_m);
    s.heading_bam = geo::bam_of_rad(rel.theta_rad);
    const bool echo = r.echo && r.range_m > 0.0;
    s.range_mm =
        echo ? static_cast<uint16_t>(std::clamp<int32_t>(geo::mm_of_m(r.range_m), 1, 65535)) : 0;
    s.half_angle_e4_rad =
        static_cast<uint16_t>(std::clamp<long>(std::lround(r.half_angle_rad * 1e4), 1, 65535));
    p.readings.push_back(s);
  }
  raw_.clear();
  path_m_ = 0.0;
  turn_rad_ = 0.0;
  batches_ = 0;
  return p;
}

void ScanWindow::on_fused_pose_jumped(const Pose2& before, const Pose2& after) {
  for (Raw& r : raw_) r.sensor = moved_with(before, after, r.sensor);
  last_robot_ = moved_with(before, after, last_robot_);
}

}  // namespace hm::slam

// Rationale
// - The anchor is the stretch's last pose, the one nearest in time to the filter's state, so a
//   match corrects the pose the filter holds now through the least relative motion.
// - Millimetres and binary angles relative to the anchor: the readings of a stretch lie within a
//   metre of it, so int16 loses nothing the map (5 cm cells) could show, and 10 bytes per reading
//   keep a 30-minute run's readings (about 150 000) near 1.5 MB. The map is always integrated
//   from this stored form, so re-rendering at unchanged poses reproduces it exactly.
