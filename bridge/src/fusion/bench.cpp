// EKF step micro-benchmarks: the structured fixed-size filter versus the dense fixed-size and
// dynamic-size instantiations of BasicEkf.
#include "hm/bridge/fusion/bench.hpp"

#include "hm/bridge/fusion/ekf.hpp"

#include <time.h>

namespace hm::fusion {

namespace {

volatile double g_sink = 0.0;  // keeps the optimiser from discarding the filter work

/// CPU time of the calling thread, ns: unlike wall time it does not count the time the thread
/// waits for a core, so a loaded machine disturbs the figure much less.
double thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e9 + double(ts.tv_nsec);
}

template <typename Filter>
double step_ns(int iterations) {
  if (iterations < 1) iterations = 1;
  Filter ekf;
  typename Filter::Vec s0 = Filter::Vec::Zero(kStateSize);
  typename Filter::Mat P0 = Filter::Mat::Identity(kStateSize, kStateSize) * 1e-2;
  ekf.reset(0.0, s0, P0);
  constexpr double kDt = 0.02;
  constexpr double kDs = 0.01;       // 0.5 m/s
  constexpr double kDtheta = 0.004;  // 0.2 rad/s
  double t = 0.0;
  double heading = 0.0;
  const double start_ns = thread_cpu_ns();
  for (int i = 0; i < iterations; ++i) {
    t += kDt;
    heading = wrap_angle_rad(heading + kDtheta);
    ekf.predict(t, kDs, kDtheta);
    ekf.update_gyro(t, kDtheta / kDt + 0.001, 1e-4);
    ekf.update_heading(t, heading, 1e-2);
  }
  const double ns = thread_cpu_ns() - start_ns;
  g_sink = g_sink + ekf.x_m() + ekf.covariance()(0, 0);
  return ns / iterations;
}

}  // namespace

double ekf_step_ns(int iterations) {
  return step_ns<Ekf>(iterations);
}

double ekf_step_ns_dense_baseline(int iterations) {
  return step_ns<BasicEkf<kStateSize, true>>(iterations);
}

double ekf_step_ns_dynamic_baseline(int iterations) {
  return step_ns<BasicEkf<Eigen::Dynamic>>(iterations);
}

}  // namespace hm::fusion
