// What this firmware build is (see runner.hpp): its compile-time drive geometry and sensor layout,
// whether a robot can run on it, and a robot loaded for it.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "hm/app/app.hpp"
#include "hm/app/app_config.hpp"
#include "hm/core/grid_config.hpp"
#include "hm/sim/run_pipeline.hpp"
#include "hm/sim/runner.hpp"
#include "hm/sim/sim_error.hpp"

namespace hm::sim {

using geo::kPi;
using geo::wrap_rad;

FirmwareGeometry firmware_geometry() {
  FirmwareGeometry g{};
  g.wheel_diameter_m = HM_CFG_APP_WHEEL_DIAMETER_UM / 1e6;
  g.base_width_m = HM_CFG_APP_WHEEL_BASE_UM / 1e6;
  g.counts_per_wheel_rev = static_cast<double>(HM_CFG_APP_COUNTS_PER_MOTOR_REV) *
                           HM_CFG_APP_GEAR_NUM / HM_CFG_APP_GEAR_DEN;
  g.sonar_count = app::kSonarCount;
  g.sonar_sweep = app::kSonarSweep;
  g.quadrature = app::kEncoderQuadrature;
  g.sonar_ring_m = app::kSonarRingMm / 1000.0;
  g.ground_sensor_fwd_m = app::kGroundSensorFwdMm / 1000.0;
  g.cell_mm = kGridCellMm;
  return g;
}

std::string firmware_compatibility(const RobotConfig& robot) {
  const FirmwareGeometry g = firmware_geometry();
  std::ostringstream build;
  build << "this firmware build has " << g.sonar_count
        << (g.sonar_sweep ? " sonar(s) on a servo" : " fixed sonars") << " and "
        << (g.quadrature ? "quadrature" : "single-channel")
        << " encoders (compile-time: HM_CFG_SONAR_COUNT, HM_CFG_SONAR_SWEEP, "
           "HM_CFG_ENCODER_QUADRATURE "
           "in mcu/boards/host/hm_board_config.hpp)";
  bool on_servo = false;
  for (const SonarMount& m : robot.sonars) on_servo = on_servo || m.on_servo;
  const bool quad = robot.drive.encoder == EncoderType::Quadrature;
  std::string why;
  if (on_servo != g.sonar_sweep) {
    why = on_servo ? "its sonar sweeps on a servo" : "its sonars are fixed";
  } else if (static_cast<int>(robot.sonars.size()) != g.sonar_count) {
    why = "it has " + std::to_string(robot.sonars.size()) + " sonars";
  } else if (quad != g.quadrature) {
    why = quad ? "it has quadrature encoders" : "it has single-channel encoders";
  } else if (!g.sonar_sweep) {
    for (size_t i = 0; i < robot.sonars.size(); ++i) {
      const double want = 2.0 * kPi * static_cast<double>(i) / g.sonar_count;
      if (std::fabs(wrap_rad(robot.sonars[i].yaw_rad - want)) > 1.0 * kPi / 180.0) {
        why = "its sonar " + std::to_string(i) + " does not look at " +
              std::to_string(static_cast<int>(std::lround(want * 180.0 / kPi))) +
              " degrees (the firmware's ring: sensor i at i * 360 / N, counter-clockwise)";
        break;
      }
    }
  }
  if (why.empty()) return "";
  return "robot '" + robot.name + "' cannot run on this firmware: " + why + ", but " + build.str();
}

std::string adapt_drive_to_firmware(RobotConfig& robot) {
  const FirmwareGeometry g = firmware_geometry();
  DriveConfig& d = robot.drive;
  const double cpr = d.encoder_on_motor_shaft ? d.counts_per_rev * d.gear_ratio : d.counts_per_rev;
  if (std::fabs(d.wheel_diameter_m - g.wheel_diameter_m) < 1e-6 &&
      std::fabs(d.base_width_m - g.base_width_m) < 1e-6 &&
      std::fabs(cpr - g.counts_per_wheel_rev) < 1e-6) {
    return "";
  }
  char note[400];
  std::snprintf(
      note, sizeof(note),
      "robot '%s': drive geometry (wheels %.0f mm, base %.0f mm, %.0f counts/turn) differs "
      "from the firmware's compile-time geometry (%.0f mm, %.0f mm, %.0f counts/turn); "
      "simulating the firmware's geometry with the preset's top speed and errors",
      robot.name.c_str(), d.wheel_diameter_m * 1e3, d.base_width_m * 1e3, cpr,
      g.wheel_diameter_m * 1e3, g.base_width_m * 1e3, g.counts_per_wheel_rev);
  const double top_speed_m_s = d.max_motor_rpm / d.gear_ratio / 60.0 * kPi * d.wheel_diameter_m;
  d.wheel_diameter_m = g.wheel_diameter_m;
  d.base_width_m = g.base_width_m;
  d.counts_per_rev = g.counts_per_wheel_rev;
  d.encoder_on_motor_shaft = false;
  d.max_motor_rpm = top_speed_m_s / (kPi * g.wheel_diameter_m) * 60.0 * d.gear_ratio;
  d.robot_radius_m = std::max(d.robot_radius_m, g.base_width_m / 2.0 + 0.01);
  return note;
}

int load_robot_for_firmware(const std::string& name, const std::string& program, RobotConfig& robot,
                            std::string& note, std::FILE* err) {
  try {
    robot = load_robot(name);
  } catch (const SimError& e) {
    std::fprintf(err, "%s: %s\n", program.c_str(), e.what());
    return e.problem().rfind("unknown robot preset", 0) == 0 ? kExitUsage : kExitRuntime;
  }
  const std::string why = firmware_compatibility(robot);
  if (!why.empty()) {
    std::fprintf(err, "%s: %s\n", program.c_str(), why.c_str());
    return kExitUsage;
  }
  note = adapt_drive_to_firmware(robot);
  if (!note.empty()) std::fprintf(err, "%s: note: %s\n", program.c_str(), note.c_str());
  return kExitOk;
}

}  // namespace hm::sim

// Rationale
// - handymap-avrsim checks its robots against this (host) build too: mcu/boards/host mirrors the
//   Mega's configuration, and the AVR image's own Hello (board, sonar count) is checked by its
//   tests.
