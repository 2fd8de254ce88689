/// @file
/// Micro-benchmarks of one EKF step for tools/bench (not tests). One step = one odometry predict,
/// one gyro update and one absolute heading update, on a circular drive at 50 Hz.
#pragma once

namespace hm::fusion {

/// Mean CPU time (of the calling thread) of one step of the production filter (Ekf: fixed size,
/// Jacobian structure spelled out) over iterations steps (>= 1; values below 1 are treated as 1).
/// Returns nanoseconds per step.
double ekf_step_ns(int iterations);

/// The same steps with the dense fixed-size variant (BasicEkf<6, true>: general 6x6 products and
/// the Joseph form as matrix products, the filter before issue 18). Returns ns per step.
double ekf_step_ns_dense_baseline(int iterations);

/// The same filter code instantiated with dynamic-size Eigen matrices (MatrixXd storage,
/// runtime size 6, dense math). Returns nanoseconds per step.
double ekf_step_ns_dynamic_baseline(int iterations);

}  // namespace hm::fusion
