/// @file
/// Keyframe storage, rendering and cell owners (keyframe_map.hpp).
#include "hm/bridge/slam/keyframe_map.hpp"

#include <algorithm>
#include <cmath>

namespace hm::slam {

uint32_t KeyframeMap::add(const PseudoScan& scan, const Pose2& pose, mapping::GlobalMap& map) {
  Keyframe k;
  k.time_s = scan.time_s;
  k.pose = pose;
  k.path_m = frames_.empty() ? 0.0 : frames_.back().path_m + scan.path_m;
  k.readings = scan.readings;
  readings_ += k.readings.size();
  frames_.push_back(std::move(k));
  const uint32_t id = static_cast<uint32_t>(frames_.size() - 1);
  integrate(id, map);
  return id;
}

void KeyframeMap::render_all(mapping::GlobalMap& map) {
  map.clear_logodds();
  owner_.clear();
  for (uint32_t i = 0; i < frames_.size(); ++i) integrate(i, map);
}

void KeyframeMap::render_readings(mapping::GlobalMap& map) const {
  map.clear_logodds();
  for (const Keyframe& k : frames_)
    for (const StoredReading& r : k.readings) map.integrate_sonar(world_reading(k.pose, r));
}

uint32_t KeyframeMap::owner(mapping::Cell c) const {
  const auto it = owner_.find(key(c));
  return it == owner_.end() ? kNoOwner : it->second;
}

size_t KeyframeMap::bytes() const {
  return readings_ * sizeof(StoredReading) + frames_.size() * sizeof(Keyframe) +
         owner_.size() * (sizeof(uint64_t) + sizeof(uint32_t) + 2 * sizeof(void*));
}

void KeyframeMap::integrate(uint32_t id, mapping::GlobalMap& map) {
  const Keyframe& k = frames_[id];
  for (const StoredReading& r : k.readings) map.integrate_sonar(world_reading(k.pose, r));
  // Owners: the cells along each echo's arc that are now occupied and had none.
  const double res = map.resolution_m();
  for (const StoredReading& r : k.readings) {
    if (r.range_mm == 0) continue;
    const mapping::SonarReading w = world_reading(k.pose, r);
    const double span = 2.0 * w.half_angle_rad;
    const int32_t n = std::max(1, static_cast<int32_t>(std::ceil(span * w.range_m / res))) + 1;
    for (int32_t j = 0; j < n; ++j) {
      const double phi = w.theta_rad - w.half_angle_rad + span * j / (n - 1);
      const mapping::Cell c =
          map.cell_of(w.x_m + w.range_m * std::cos(phi), w.y_m + w.range_m * std::sin(phi));
      if (map.cell_class(c) == mapping::CellClass::Occupied) owner_.emplace(key(c), id);
    }
  }
}

}  // namespace hm::slam
