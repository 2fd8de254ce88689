/// @file
/// KeyframeMap: the keyframes (one per pseudo-scan: anchor pose and readings relative to it) and
/// the log-odds layer they render, with the keyframe that first made each occupied cell
/// occupied (its owner: a scan matched against that cell constrains its pose against the
/// owner's). After a loop closure moves the keyframes, render_all() rebuilds the log-odds layer
/// from the stored readings along the corrected trajectory; the counts layer is kept.
#pragma once
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "hm/bridge/mapping/global_map.hpp"
#include "hm/bridge/slam/pseudo_scan.hpp"

namespace hm::slam {

/// One keyframe.
struct Keyframe {
  double time_s = 0.0;  ///< anchor time (firmware clock), s
  Pose2 pose;           ///< pose the map is rendered at (map frame)
  double path_m = 0.0;  ///< distance driven from the first keyframe to this one, m
  std::vector<StoredReading> readings;
};

/// Keyframes and cell owners. Not thread-safe.
class KeyframeMap {
 public:
  static constexpr uint32_t kNoOwner = UINT32_MAX;

  /// Stores scan as a keyframe at pose and integrates its readings into map (in order); cells of
  /// its echo arcs that are Occupied afterwards and had no owner get this keyframe. Returns its
  /// index.
  uint32_t add(const PseudoScan& scan, const Pose2& pose, mapping::GlobalMap& map);
  /// Clears map's log-odds layer and integrates every keyframe at its pose, oldest first (the
  /// order of the first integration, so unchanged poses give the same layer); owners start over.
  void render_all(mapping::GlobalMap& map);

  /// Clears map's log-odds layer and integrates every keyframe's readings at its pose (owners
  /// untouched): the same rendering for a second map.
  void render_readings(mapping::GlobalMap& map) const;

  size_t size() const { return frames_.size(); }
  const Keyframe& at(uint32_t i) const { return frames_[i]; }
  /// Moves keyframe i (the map follows at the next render_all()).
  void set_pose(uint32_t i, const Pose2& p) { frames_[i].pose = p; }
  /// Owner keyframe of cell c, or kNoOwner.
  uint32_t owner(mapping::Cell c) const;
  /// Readings stored over all keyframes.
  size_t readings() const { return readings_; }
  /// Approximate memory held by the keyframes and owners, bytes.
  size_t bytes() const;

 private:
  void integrate(uint32_t id, mapping::GlobalMap& map);
  static uint64_t key(mapping::Cell c) {
    return (uint64_t(uint32_t(c.x)) << 32) | uint64_t(uint32_t(c.y));
  }

  std::vector<Keyframe> frames_;
  std::unordered_map<uint64_t, uint32_t> owner_;
  size_t readings_ = 0;
};

}  // namespace hm::slam
