/// @file
/// Rest stops (BridgeCore, see BridgeConfig::rest_heading_budget_rad): when to stop the robot for a
/// gyro-bias rest, when to let it go on, and which sonar readings of a stop are mapped.
#include "hm/bridge/link/bridge_core.hpp"

#include <cstdio>
#include <string>

namespace hm::link {

namespace {

std::string fixed(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace

bool BridgeCore::rest_hold(double now_s) {
  if (hold_.active) {
    const bool rested = fusion_.rest_intervals() >= hold_.rest_target;
    if (!rested && now_s < hold_.until_s) return true;
    hold_.active = false;
    if (!rested) {
      hold_.next_allowed_s = now_s + cfg_.rest_retry_s;
      log("rest stop " + std::to_string(counters_.rest_holds) + ": no rest detected in " +
          fixed(cfg_.rest_hold_max_s, 1) + " s (robot or gyro not still); next try in " +
          fixed(cfg_.rest_retry_s, 0) + " s");
    }
    send_mode(hold_.resume_mode);
    if (!exploration_.waypoints().empty()) send_waypoints();
    return false;
  }
  const bool moving_mode = mode_ == static_cast<uint8_t>(proto::RobotMode::Goal) ||
                           mode_ == static_cast<uint8_t>(proto::RobotMode::Explore);
  const double budget_rad = cfg_.rest_heading_budget_rad < 0.0
                                ? 0.5 * cfg_.map.resolution_m / cfg_.map.sonar.max_range_m
                                : cfg_.rest_heading_budget_rad;
  if (budget_rad <= 0.0 || !fusion_.started() || !moving_mode || exploration_.done() ||
      now_s < hold_.next_allowed_s ||
      fusion_.heading_drift_since_rest_rad(fusion_.time_s()) <= budget_rad) {
    return false;
  }
  hold_.active = true;
  hold_.resume_mode = mode_;
  hold_.rest_start = fusion_.rest_intervals();
  hold_.rest_target = hold_.rest_start + cfg_.rest_hold_intervals;
  hold_.sensors_mapped = 0;
  hold_.until_s = now_s + cfg_.rest_hold_max_s;
  ++counters_.rest_holds;
  if (counters_.rest_holds == 1) {
    log("rest stop: the robot stands still for a few seconds to learn the gyro bias (heading "
        "uncertainty " +
        fixed(fusion_.heading_drift_since_rest_rad(fusion_.time_s()) * 57.29577951308232, 2) +
        " deg since the last rest); counted as link.rest_holds in the report, --rest-stops off "
        "turns them off");
  }
  send_mode(static_cast<uint8_t>(proto::RobotMode::Idle));
  return true;
}

bool BridgeCore::keep_first_at_rest(std::vector<mapping::RangeReading>& readings) {
  if (fusion_.rest_intervals() <= hold_.rest_start) return !readings.empty();  // still stopping
  // Standing still for a rest: each sensor's first reading from where the robot stands is
  // mapped, the ones after it are not. They repeat it, and repeated readings from one pose are
  // not independent evidence: the map must not depend on how long the robot stood.
  size_t kept = 0;
  for (const mapping::RangeReading& r : readings) {
    const uint32_t bit = r.sensor_index < 32 ? (1u << r.sensor_index) : 0u;
    if (bit != 0 && (hold_.sensors_mapped & bit) != 0) continue;
    hold_.sensors_mapped |= bit;
    readings[kept++] = r;
  }
  counters_.readings_repeated_at_rest += readings.size() - kept;
  readings.resize(kept);
  return kept > 0;
}

}  // namespace hm::link
