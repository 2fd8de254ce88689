/// @file
/// Micro-benchmarks of one EKF step for tools/bench (not tests). One step = one odometry predict,
/// one gyro update and one absolute heading update, on a circular drive at 50 Hz.
#pragma once

namespace hm::fusion {

/// Mean wall time of one step of the fixed-size (Eigen 6x6) filter over iterations steps
/// (>= 1; values below 1 are treated as 1). Returns nanoseconds per step.
double ekf_step_ns(int iterations);

/// The same filter code instantiated with dynamic-size Eigen matrices (MatrixXd storage,
/// runtime size 6): the heap-free fixed-size variant's baseline. Returns nanoseconds per step.
double ekf_step_ns_dynamic_baseline(int iterations);

}  // namespace hm::fusion
