// The step loop (see run_loop.hpp).
#include "hm/sim/run_loop.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <ctime>
#include <thread>

namespace hm::sim {
namespace {

volatile std::sig_atomic_t g_stop = 0;

uint64_t us_of_s(double s) {
  return static_cast<uint64_t>(std::llround(s * 1e6));
}

}  // namespace

const char* stop_reason_name(StopReason r) {
  switch (r) {
    case StopReason::MaxTime:
      return "max-sim-s";
    case StopReason::Done:
      return "done";
    case StopReason::ReplayEnd:
      return "replay-end";
    case StopReason::Interrupted:
      return "interrupted";
    case StopReason::Watchdog:
      return "watchdog";
    case StopReason::ReplayDiverged:
      return "replay-diverged";
    case StopReason::CpuStopped:
      return "cpu-stopped";
  }
  return "?";
}

bool stop_is_failure(StopReason r) {
  return r == StopReason::Watchdog || r == StopReason::ReplayDiverged ||
         r == StopReason::CpuStopped;
}

void request_stop() {
  g_stop = 1;
}
void clear_stop_request() {
  g_stop = 0;
}
bool stop_requested() {
  return g_stop != 0;
}

double wall_now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

TrajectorySample sample_trajectory(const FirmwareTarget& target,
                                   const std::function<bool(Pose2&, double&)>& estimate) {
  TrajectorySample s;
  s.t_s = target.now_s();
  if (const SimRobot* rb = target.robot()) {
    s.true_world = rb->body.pose();
    s.true_map = target.frame().to_map(s.true_world);
  }
  if (estimate) s.has_estimate = estimate(s.estimate, s.estimate_stamp_s);
  s.firmware = target.firmware_pose();
  return s;
}

LoopResult run_loop(FirmwareTarget& target, const LoopOptions& opt, const LoopHooks& hooks) {
  LoopResult res;
  const bool sample = opt.trajectory_period_s > 0.0;
  const uint64_t traj_period_us = sample ? us_of_s(opt.trajectory_period_s) : 0;
  const uint64_t progress_period_us =
      opt.progress_period_s > 0.0 ? us_of_s(opt.progress_period_s) : 0;
  uint64_t next_traj_us = target.now_us();
  uint64_t next_progress_us = target.now_us() + progress_period_us;
  if (sample) {
    res.trajectory.push_back(sample_trajectory(target, hooks.estimate));
    next_traj_us += traj_period_us;
  }
  const double wall0 = wall_now_s();
  const std::clock_t cpu0 = std::clock();
  while (true) {
    const double w0 = wall_now_s();
    const bool running = target.step();
    const double w1 = wall_now_s();
    res.busy_wall_s += w1 - w0;
    const uint64_t now_us = target.now_us();
    const double now_s = target.now_s();
    if (sample && now_us >= next_traj_us) {
      next_traj_us = now_us + traj_period_us;
      res.trajectory.push_back(sample_trajectory(target, hooks.estimate));
    }
    if (hooks.progress && progress_period_us > 0 && now_us >= next_progress_us) {
      next_progress_us += progress_period_us;
      hooks.progress(now_s, res.busy_wall_s);
    }
    if (!running) {
      res.reason = target.stop_reason();
      break;
    }
    bool over = true;
    if (stop_requested()) {
      res.reason = StopReason::Interrupted;
    } else if (hooks.done && hooks.done(now_s)) {
      res.reason = StopReason::Done;
    } else if (now_s >= opt.max_sim_s - 1e-9) {
      res.reason = StopReason::MaxTime;
    } else {
      over = false;
    }
    if (over) {
      target.finish(res.reason);
      break;
    }
    if (hooks.after_step) hooks.after_step();
    if (opt.realtime_factor > 0.0) {
      const double ahead_s = wall0 + now_s / opt.realtime_factor - wall_now_s();
      if (ahead_s > 0.002) std::this_thread::sleep_for(std::chrono::duration<double>(ahead_s));
    }
  }
  res.wall_s = wall_now_s() - wall0;
  res.cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  return res;
}

}  // namespace hm::sim

// Rationale
// - Precedence within one step: the target's own ends (watchdog, CPU stop, replay end or
//   divergence) first, then a requested stop, then "done", then the time limit; so a run that is
//   done at its last allowed step reports done.
// - The trajectory and progress schedules run on the target's integer microsecond clock (no
//   floating-point drift): a sample at t = 0 (after boot, before the first step), then the first
//   step at or after each period since the previous sample, the step that ended the run included.
// - The progress hook sees the busy wall time (res.busy_wall_s), not the paced one, so its speed
//   figure says how much faster than real time the run could go.
