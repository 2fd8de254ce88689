// EKF step micro-benchmarks: fixed-size versus dynamic-size instantiation of BasicEkf.
#include "hm/bridge/fusion/bench.hpp"

#include "hm/bridge/fusion/ekf.hpp"

#include <chrono>

namespace hm::fusion {

namespace {

volatile double g_sink = 0.0;  // keeps the optimiser from discarding the filter work

template <int N>
double step_ns(int iterations) {
  if (iterations < 1) iterations = 1;
  BasicEkf<N> ekf;
  typename BasicEkf<N>::Vec s0 = BasicEkf<N>::Vec::Zero(kStateSize);
  typename BasicEkf<N>::Mat P0 = BasicEkf<N>::Mat::Identity(kStateSize, kStateSize) * 1e-2;
  ekf.reset(0.0, s0, P0);
  constexpr double kDt = 0.02;
  constexpr double kDs = 0.01;       // 0.5 m/s
  constexpr double kDtheta = 0.004;  // 0.2 rad/s
  double t = 0.0;
  double heading = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < iterations; ++i) {
    t += kDt;
    heading = wrap_angle_rad(heading + kDtheta);
    ekf.predict(t, kDs, kDtheta);
    ekf.update_gyro(t, kDtheta / kDt + 0.001, 1e-4);
    ekf.update_heading(t, heading, 1e-2);
  }
  const auto stop = std::chrono::steady_clock::now();
  g_sink = g_sink + ekf.x_m() + ekf.covariance()(0, 0);
  const double ns = std::chrono::duration<double, std::nano>(stop - start).count();
  return ns / iterations;
}

}  // namespace

double ekf_step_ns(int iterations) {
  return step_ns<kStateSize>(iterations);
}

double ekf_step_ns_dynamic_baseline(int iterations) {
  return step_ns<Eigen::Dynamic>(iterations);
}

}  // namespace hm::fusion
