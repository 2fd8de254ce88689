// The one step loop of every simulated run: step the firmware target, sample the trajectory,
// report progress, stop on a signal, on "done" or at the time limit, pace to the wall clock.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "hm/sim/firmware_target.hpp"

namespace hm::sim {

/// How the loop runs.
struct LoopOptions {
  double max_sim_s =
      std::numeric_limits<double>::infinity();  ///< stop (MaxTime) at this simulated time
  double trajectory_period_s = 0.1;  ///< trajectory sample period, simulated s (0 = no trajectory)
  double progress_period_s = 0.0;    ///< progress hook period, simulated s (0 = never)
  double realtime_factor = 0.0;  ///< pace at this many simulated s per wall-clock s (0 = unpaced)
};

/// What the loop calls (each may be empty).
struct LoopHooks {
  std::function<bool(Pose2& estimate, double& stamp_s)>
      estimate;  ///< the peer's estimate for a trajectory sample and its time, s (false: none)
  std::function<bool(double now_s)> done;  ///< after a step: true ends the run (Done)
  std::function<void(double now_s, double busy_wall_s)> progress;  ///< every progress_period_s
  std::function<void()> after_step;  ///< after each step that did not end the run
};

/// How the loop ended, and what it measured.
struct LoopResult {
  StopReason reason = StopReason::MaxTime;
  std::vector<TrajectorySample> trajectory;  ///< at t = 0, then every trajectory_period_s
  double wall_s = 0.0;                       ///< wall-clock time of the whole loop, s
  double busy_wall_s = 0.0;  ///< wall-clock time inside the target's step() (no pacing), s
  double cpu_s = 0.0;        ///< this process's CPU time during the loop, s
};

/// Runs @p target until it ends the run itself, a stop is requested (Interrupted), hooks.done
/// says so (Done) or opt.max_sim_s is reached (MaxTime), in that order of precedence within a step.
LoopResult run_loop(FirmwareTarget& target, const LoopOptions& opt, const LoopHooks& hooks);

/// Asks the running loop to stop at its next step (async-signal-safe; signal handlers call it).
void request_stop();
/// Clears a stop request (at the start of a run).
void clear_stop_request();
/// True once request_stop() was called since the last clear_stop_request().
bool stop_requested();
/// Wall-clock time, s (monotonic; for durations).
double wall_now_s();

/// The sample @p target gives now, with @p estimate (may be empty) asked for the peer's estimate.
TrajectorySample sample_trajectory(const FirmwareTarget& target,
                                   const std::function<bool(Pose2&, double&)>& estimate);

}  // namespace hm::sim
