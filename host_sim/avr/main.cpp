// handymap-avrsim: the AVR firmware image on an emulated ATmega2560 (simavr) in the simulated
// world (handymap-avrsim-uno: the Uno's image on an ATmega328P, built with the Uno's firmware
// configuration), its UART connected to the bridge in-process (BridgeCore) or to a pseudo-terminal
// for the real handymap-bridge. The same run pipeline, options, outputs and exit codes as
// handymap-sim (report.json, trajectory.csv and, with the bridge, the map files), plus the AVR
// figures (cycles, emulation speed, stack high-water mark) in the report's "avr" section.
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "hm/avrsim/avr_mission.hpp"
#include "hm/sim/run_options.hpp"
#include "hm/sim/run_pipeline.hpp"
#include "hm/sim/runner.hpp"

namespace {

namespace sim = hm::sim;
using hm::avrsim::AvrMission;

#if defined(HM_AVRSIM_UNO)
constexpr const char* kProgram = "handymap-avrsim-uno";
constexpr const char* kMcu = "atmega328p";
constexpr const char* kPreset = "avr-uno";
constexpr const char* kDefaultRobot = "handyboard";
#else
constexpr const char* kProgram = "handymap-avrsim";
constexpr const char* kMcu = "atmega2560";
constexpr const char* kPreset = "avr-mega2560";
constexpr const char* kDefaultRobot = "thesis";
#endif

void on_signal(int) {
  sim::request_stop();
}

/// handymap-avrsim's options: the common ones plus the firmware image.
struct AvrSettings : sim::RunSettings {
  std::string elf_path;
  std::string wiring_faults;
  double watchdog_reset_at_s = -1.0;  ///< < 0: none
};

int run(const AvrSettings& s) {
  sim::clear_stop_request();
  std::optional<sim::World> world;
  if (const int rc = sim::load_world_checked(s.world_path, kProgram, world, stderr);
      rc != sim::kExitOk)
    return rc;
  sim::RobotConfig robot;
  std::string note;
  if (const int rc = sim::load_robot_for_firmware(s.robot, kProgram, robot, note, stderr);
      rc != sim::kExitOk) {
    return rc;
  }
  if (!std::filesystem::exists(s.elf_path)) {
    std::fprintf(stderr, "%s: %s: firmware image not found (build the %s preset)\n", kProgram,
                 s.elf_path.c_str(), kPreset);
    return sim::kExitRuntime;
  }
  hm::avrsim::AvrSimOptions opt;
  opt.elf_path = s.elf_path;
  opt.mcu = kMcu;
  opt.seed = s.seed;
  if (const std::string why = hm::avrsim::parse_wiring_faults(s.wiring_faults, &opt.faults);
      !why.empty()) {
    std::fprintf(stderr, "%s: --wiring-faults: %s\n", kProgram, why.c_str());
    return sim::kExitUsage;
  }
  std::unique_ptr<AvrMission> mission;
  try {
    mission = std::make_unique<AvrMission>(*world, robot, opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return sim::kExitRuntime;
  }
  if (s.watchdog_reset_at_s >= 0.0) {
    mission->schedule_watchdog_reset(static_cast<uint64_t>(s.watchdog_reset_at_s * 1e6));
  }
  sim::RunPlan plan;
  plan.program = kProgram;
  plan.mode = s.pty ? "avrsim-pty" : "avrsim";
  plan.world_path = s.world_path;
  plan.world = &*world;
  plan.robot_name = robot.name;
  plan.sonar_noise_frac = robot.sonar.noise_frac;
  plan.seed = std::to_string(s.seed);
  plan.explore = s.explore;
  plan.cell_mm = s.cell_mm > 0 ? s.cell_mm : sim::firmware_geometry().cell_mm;
  plan.link_fault_rate = s.link_fault_rate;
  plan.fault_seed = s.seed;
  if (!note.empty()) plan.notes.push_back(note);
  return sim::run_pipeline(s, plan, *mission, stdout, stderr);
}

}  // namespace

int main(int argc, char** argv) {
  AvrSettings s;
  s.robot = kDefaultRobot;
  CLI::App app{std::string(kProgram) + ": the AVR firmware image on an emulated " + kMcu +
               " (simavr) in a simulated world"};
  const sim::RunOptionHandles h = sim::add_run_options(app, s);
  h.world->required();
  app.add_option("--elf", s.elf_path,
                 std::string("firmware image (build/") + kPreset + "/mcu/app/handymap-fw.elf)")
      ->required();
  app.add_option("--wiring-faults", s.wiring_faults,
                 "hardware faults of the simulated board, comma-separated: sonarN-unplugged, "
                 "left|right-encoder-reversed, left|right-motor-reversed (for --check)");
  app.add_option("--watchdog-reset-at", s.watchdog_reset_at_s,
                 "reset the emulated CPU as its watchdog would at this simulated time, s (SRAM "
                 "kept, MCUSR.WDRF set)")
      ->check(CLI::NonNegativeNumber);
  if (const int rc = sim::parse_run_options(app, argc, argv); rc >= 0) return rc;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  return run(s);
}
