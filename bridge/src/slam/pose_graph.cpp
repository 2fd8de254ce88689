/// @file
/// PoseGraph on Ceres (pose_graph.hpp; residual written once at the end).
#include "hm/bridge/slam/pose_graph.hpp"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>

#include <chrono>
#include <cmath>

namespace hm::slam {
namespace {

template <typename T>
T normalize_angle(const T& a) {
  const T two_pi(2.0 * geo::kPi);
  return a - two_pi * ceres::floor((a + T(geo::kPi)) / two_pi);
}

/// Residual of one edge: sqrt_info * ([R(a)^T (t_b - t_a) - t_ab; theta_b - theta_a - theta_ab]).
struct EdgeResidual {
  EdgeResidual(const geo::Pose2& rel, const Eigen::Matrix3d& sqrt_info)
      : rel_(rel), sqrt_info_(sqrt_info) {}

  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    const T c = ceres::cos(a[2]);
    const T s = ceres::sin(a[2]);
    const T dx = b[0] - a[0];
    const T dy = b[1] - a[1];
    Eigen::Matrix<T, 3, 1> e;
    e(0) = c * dx + s * dy - T(rel_.x_m);
    e(1) = -s * dx + c * dy - T(rel_.y_m);
    e(2) = normalize_angle(b[2] - a[2] - T(rel_.theta_rad));
    const Eigen::Matrix<T, 3, 1> w = sqrt_info_.cast<T>() * e;
    r[0] = w(0);
    r[1] = w(1);
    r[2] = w(2);
    return true;
  }

  geo::Pose2 rel_;
  Eigen::Matrix3d sqrt_info_;
};

Eigen::Vector3d whitened(const GraphEdge& e, const geo::Pose2& a, const geo::Pose2& b) {
  const geo::Pose2 r = geo::relative(a, b);
  const Eigen::Vector3d d(r.x_m - e.relative.x_m, r.y_m - e.relative.y_m,
                          geo::wrap_rad(r.theta_rad - e.relative.theta_rad));
  return e.sqrt_info * d;
}

}  // namespace

uint32_t PoseGraph::add_node(const geo::Pose2& p) {
  poses_.push_back(p);
  return static_cast<uint32_t>(poses_.size() - 1);
}

bool PoseGraph::add_edge(uint32_t from, uint32_t to, const geo::Pose2& relative,
                         const Eigen::Matrix3d& cov, bool robust) {
  if (from >= poses_.size() || to >= poses_.size() || from == to || !cov.allFinite()) return false;
  const Eigen::Matrix3d sym = 0.5 * (cov + cov.transpose());
  const Eigen::LLT<Eigen::Matrix3d> llt(sym.inverse());
  if (llt.info() != Eigen::Success || !(sym.determinant() > 0.0)) return false;
  GraphEdge e;
  e.from = from;
  e.to = to;
  e.relative = relative;
  e.sqrt_info = llt.matrixU();
  e.robust = robust;
  edges_.push_back(e);
  return true;
}

double PoseGraph::cost() const {
  double c = 0.0;
  for (const GraphEdge& e : edges_)
    c += 0.5 * whitened(e, poses_[e.from], poses_[e.to]).squaredNorm();
  return c;
}

GraphSolveResult PoseGraph::optimize(uint32_t fixed, int max_iterations) {
  GraphSolveResult out;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<double> x(poses_.size() * 3);
  for (size_t i = 0; i < poses_.size(); ++i) {
    x[3 * i] = poses_[i].x_m;
    x[3 * i + 1] = poses_[i].y_m;
    x[3 * i + 2] = poses_[i].theta_rad;
  }
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  for (const GraphEdge& e : edges_) {
    auto* cost = new ceres::AutoDiffCostFunction<EdgeResidual, 3, 3, 3>(
        new EdgeResidual(e.relative, e.sqrt_info));
    ceres::LossFunction* loss = e.robust ? new ceres::HuberLoss(3.0) : nullptr;
    problem.AddResidualBlock(cost, loss, &x[3 * size_t(e.from)], &x[3 * size_t(e.to)]);
  }
  if (fixed < poses_.size() && problem.HasParameterBlock(&x[3 * size_t(fixed)])) {
    problem.SetParameterBlockConstant(&x[3 * size_t(fixed)]);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type =
      ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ? ceres::SUITE_SPARSE
                                                                            : ceres::EIGEN_SPARSE;
  so.max_num_iterations = max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  out.iterations = static_cast<int>(summary.iterations.size());
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.ok = summary.IsSolutionUsable();
  if (out.ok) {
    for (size_t i = 0; i < poses_.size(); ++i) {
      poses_[i] = geo::Pose2{x[3 * i], x[3 * i + 1], geo::wrap_rad(x[3 * i + 2])};
    }
  }
  out.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace hm::slam

// Residual
// For nodes a = (t_a, theta_a), b = (t_b, theta_b) and an edge measuring b in a's frame as
// (t_ab, theta_ab): e = [R(theta_a)^T (t_b - t_a) - t_ab; wrap(theta_b - theta_a - theta_ab)],
// whitened by the upper Cholesky factor U of the information (U^T U = cov^-1), so |U e|^2 is the
// Mahalanobis distance. Angles stay plain numbers wrapped in the residual (the formulation of
// Ceres's slam/pose_graph_2d example): no manifold is needed for a planar heading. The Huber
// threshold of 3 whitened units leaves a consistent edge quadratic and lets an inconsistent one
// pull only linearly.
