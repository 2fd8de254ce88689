/// @file
/// Wire conversion: the firmware's messages (millimetres, binary angles, packed 4-bit cells,
/// per-reading status codes) into the bridge's mapping types (metres, radians, cells).
#pragma once
#include <cstdint>
#include <vector>

#include "hm/bridge/mapping/global_map.hpp"
#include "hm/bridge/mapping/scan_registration.hpp"
#include "hm/bridge/mapping/sonar_model.hpp"
#include "hm/proto/messages.hpp"

namespace hm::link {

/// The firmware's pose in a Telemetry or a SonarScan (its frame: m, rad in [-pi, pi)).
geo::Pose2 firmware_pose(int32_t x_mm, int32_t y_mm, uint16_t heading_bam);

/// The readings of a batch the map can use: Ok readings as echoes, NoEcho / AboveMaxRange as
/// "no echo"; others (below minimum range, glitches) are left out.
std::vector<mapping::RangeReading> range_readings(const proto::SonarScan& s);

/// A GridStrip's cells unpacked (global cell coordinates, 4-bit codes, 0 = never observed).
mapping::CountStrip count_strip(const proto::GridStrip& s);

/// One changed cell of the firmware window, in global cells.
struct CountCell {
  mapping::Cell cell;
  uint8_t code = 0;  ///< 1..15 (never 0: "never observed" does not erase the map)
};
/// The cells of a GridDelta whose code is not 0, for a window grid_w_cells wide.
std::vector<CountCell> count_cells(const proto::GridDelta& d, uint16_t grid_w_cells);

/// The mounts a SonarMounts message describes (index i at bearing first + i * step, radius_mm
/// from the origin, looking outwards), each with cone half-angle half_angle_rad.
std::vector<mapping::SonarMount> sonar_mounts(const proto::SonarMounts& m, double half_angle_rad);

}  // namespace hm::link
