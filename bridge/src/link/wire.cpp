/// @file
/// Firmware messages to mapping types (wire.hpp).
#include "hm/bridge/link/wire.hpp"

#include <cmath>

#include "hm/status.hpp"

namespace hm::link {

geo::Pose2 firmware_pose(int32_t x_mm, int32_t y_mm, uint16_t heading_bam) {
  return geo::pose_of_mm_bam(x_mm, y_mm, heading_bam);
}

std::vector<mapping::RangeReading> range_readings(const proto::SonarScan& s) {
  std::vector<mapping::RangeReading> out;
  for (uint8_t i = 0; i < s.count && i < proto::SonarScan::kMaxReadings; ++i) {
    const proto::SonarReading& r = s.readings[i];
    const Status st = static_cast<Status>(r.status);
    bool echo = true;
    if (st == Status::NoEcho || st == Status::AboveMaxRange) {
      echo = false;
    } else if (st != Status::Ok) {
      continue;
    }
    out.push_back(mapping::RangeReading{r.sensor_index, r.range_mm / 1000.0, echo});
  }
  return out;
}

mapping::CountStrip count_strip(const proto::GridStrip& s) {
  mapping::CountStrip cs;
  cs.x0 = s.origin_x_cells;
  cs.y0 = s.origin_y_cells;
  cs.axis = s.axis == static_cast<uint8_t>(proto::StripAxis::Column) ? proto::StripAxis::Column
                                                                     : proto::StripAxis::Row;
  cs.codes.resize(s.length_cells);
  for (size_t i = 0; i < s.length_cells; ++i) {
    const uint8_t b = s.cells_packed[i / 2];
    cs.codes[i] = static_cast<uint8_t>((i & 1u) != 0 ? (b >> 4) : (b & 0x0Fu));
  }
  return cs;
}

std::vector<CountCell> count_cells(const proto::GridDelta& d, uint16_t grid_w_cells) {
  std::vector<CountCell> out;
  if (grid_w_cells == 0) return out;
  for (uint8_t i = 0; i < d.count && i < proto::GridDelta::kMaxCells; ++i) {
    const proto::CellValue& c = d.cells[i];
    if (c.value == 0) continue;  // "never observed" (a re-entered area) never erases the map
    out.push_back(CountCell{mapping::Cell{d.origin_x_cells + c.cell_index % grid_w_cells,
                                          d.origin_y_cells + c.cell_index / grid_w_cells},
                            c.value});
  }
  return out;
}

std::vector<mapping::SonarMount> sonar_mounts(const proto::SonarMounts& m, double half_angle_rad) {
  std::vector<mapping::SonarMount> out;
  const double r_m = m.radius_mm / 1000.0;
  for (uint8_t i = 0; i < m.count; ++i) {
    const uint16_t bam = static_cast<uint16_t>(m.first_bearing_bam + i * m.step_bam);
    const double b = bam * geo::kRadPerBam;  // [0, 2 pi): the firmware's bearing, unwrapped
    out.push_back(mapping::SonarMount{m.origin_x_mm / 1000.0 + r_m * std::cos(b),
                                      m.origin_y_mm / 1000.0 + r_m * std::sin(b), geo::wrap_rad(b),
                                      half_angle_rad});
  }
  return out;
}

}  // namespace hm::link
