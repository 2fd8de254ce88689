// handymap-sim's runs, as functions the CLI and the tests share: a simulated (or replayed) run with
// the bridge in-process, the pty mode for the real handymap-bridge, and the square and landmark
// demos. Also the pieces of the output: the ground truth in the map frame, the ASCII preview and
// trajectory.csv.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hm/bridge/mapping/accuracy.hpp"
#include "hm/bridge/mapping/global_map.hpp"
#include "hm/sim/robot_config.hpp"
#include "hm/sim/runner.hpp"
#include "hm/sim/world.hpp"

namespace hm::sim {

/// Everything the CLI can ask for (see handymap-sim --help).
struct SimSettings {
  std::string world_path;          ///< required except for --replay and --demo
  std::string robot = "thesis";    ///< preset name or YAML path
  uint64_t seed = 1;
  double max_sim_s = 900.0;
  std::string explore = "frontier";
  int cell_mm = 0;                 ///< bridge map cell; 0 = the firmware's
  std::string out_dir;             ///< "" = write nothing
  bool pty = false;
  std::string pty_link;
  double link_fault_rate = 0.0;    ///< per-byte fault probability on the UART, both directions
                                   ///< (drop, bit flip, duplicate, insert; FaultPeer); 0 = none
  std::string replay_path;
  std::string demo;                ///< "", "square" or "landmark"
  double progress_s = 10.0;        ///< progress line period (simulated s); 0 = none
  double settle_s = 1.0;           ///< simulated time after exploration is done (last map traffic)
  double pose_hz = 2.0;            ///< bridge PoseCorrection rate (as handymap-bridge --pose-hz)
  bool imu = true;                 ///< feed the simulated IMU to the bridge's EKF
  bool print_report = true;        ///< print the report summary and the map preview on stdout
  int http_port = -1;              ///< live view on 127.0.0.1:PORT during the run (0 = any free
                                   ///< port, -1 = none); sim and replay modes only
  double http_linger_s = 0.0;      ///< wall-clock s to keep serving the final map after the run
  double realtime_factor = 0.0;    ///< pace the run at this many simulated s per wall-clock s
                                   ///< (0 = as fast as possible); sim and replay modes only
};

/// Exit codes: 0 ok, 1 runtime error, 2 usage error (bad argument value, incompatible robot).
constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;

/// Runs what @p s asks for, writing outputs to s.out_dir (report.html beside report.json), the
/// report, the preview and, with s.http_port >= 0, the live view's URL to @p out, and progress and
/// errors to @p err. Returns the exit code (kExitRuntime when the live view's port cannot be
/// opened, kExitUsage for --http with --pty or --demo).
int run_sim_main(const SimSettings& s, std::FILE* out, std::FILE* err);

/// Requests the running session to stop at its next step (async-signal-safe).
void request_stop();

/// Ground truth of @p world as seen from the firmware's map frame (origin at @p start, x along its
/// heading), at the world's resolution: Occupied where the world is solid, Free where its value is
/// in [0, 100 * free_thresh], Unknown elsewhere (and outside the map).
mapping::TruthGrid truth_in_map_frame(const World& world, const Pose2& start);

/// ASCII preview of the class layer over its observed bounds, at most @p max_cols columns (each
/// character covers k x 2k cells: '#' any occupied, '.' any free, ' ' unknown), with 'R' at
/// @p robot (map frame). Lines end with '\n'; top line = largest y.
std::string ascii_preview(const mapping::GlobalMap& map, mapping::Point2 robot, int max_cols = 100);

/// Writes trajectory.csv (header line, then one line per sample). Returns "" or an error naming
/// the file.
std::string write_trajectory_csv(const std::vector<TrajectorySample>& samples, const std::string& path);

/// Result of one run of the square demo.
struct SquareResult {
  std::string method;           ///< "firmware Mode Square" or "Goal-mode waypoints"
  bool completed = false;       ///< the square finished (robot stopped) before 120 s
  double sim_s = 0.0;
  double error_m = 0.0;         ///< true distance of the end point from the start
  double heading_error_deg = 0.0;  ///< true final heading minus the intended one
  double firmware_error_m = 0.0;   ///< distance of the firmware's own end pose from the start
  double odometry_error_m = 0.0;   ///< firmware belief minus truth at the end
  double distance_m = 0.0;
  uint32_t collisions = 0;
};

/// The lab's square (914 mm legs, 90 degree turns) in an open 4 x 4 m room: the firmware's Mode
/// Square when this build accepts it, else Goal-mode waypoints at the four corners. @p zero_errors: the robot's slip and systematic errors set to 0. Throws SimError when the
/// robot cannot run on this firmware.
SquareResult run_square_demo(RobotConfig robot, uint64_t seed, bool zero_errors);

/// One landmark correction seen during the landmark demo.
struct LandmarkFix {
  double t_s = 0.0;
  double error_before_m = 0.0;  ///< |firmware pose - truth| just before
  double error_after_m = 0.0;   ///< just after
};

/// Result of one run of the landmark demo.
struct LandmarkResult {
  bool completed = false;
  double sim_s = 0.0;
  int landmarks = 0;             ///< tape lines given to the firmware
  uint16_t fixes = 0;            ///< accepted corrections (AppStatus::landmark_fixes)
  uint16_t rejects = 0;
  double final_error_m = 0.0;    ///< |firmware pose - truth| at the end
  double max_error_m = 0.0;      ///< largest |firmware pose - truth| on the way
  std::vector<LandmarkFix> fix_log;
};

/// Two laps of a 3 m square in a 5 x 5 m room with four tape lines crossing the path, the robot
/// fitted with a ground sensor where the firmware expects it and given a 3 % wheel-size error
/// (both wheels; base-width error 0, slip as the preset). @p use_landmarks: give the firmware
/// the tape table (else it sees the tape but cannot match it).
LandmarkResult run_landmark_demo(RobotConfig robot, uint64_t seed, bool use_landmarks);

}  // namespace hm::sim
