/// @file
/// PoseGraph: planar keyframe poses joined by relative-pose edges (odometry between consecutive
/// keyframes, scan matches between a keyframe and the keyframe whose map it matched), optimised
/// by Ceres (sparse Levenberg-Marquardt, one node held fixed). Match edges can carry a robust
/// loss, so one false loop closure bends the graph less than a true one.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "hm/bridge/geometry/geometry.hpp"

namespace hm::slam {

/// One relative-pose constraint: pose `to` seen from pose `from`.
struct GraphEdge {
  uint32_t from = 0;
  uint32_t to = 0;
  geo::Pose2 relative;  ///< from^-1 * to (m, rad)
  Eigen::Matrix3d sqrt_info =
      Eigen::Matrix3d::Identity();  ///< upper Cholesky factor of the information
  bool robust = false;              ///< Huber loss on the whitened residual
};

/// What one optimisation did.
struct GraphSolveResult {
  bool ok = false;  ///< the solver converged or stopped usefully
  int iterations = 0;
  double initial_cost = 0.0;  ///< half the squared whitened residuals
  double final_cost = 0.0;
  double time_ms = 0.0;  ///< wall time of the solve
};

/// The graph. Not thread-safe.
class PoseGraph {
 public:
  /// Adds a node at pose p (map frame); returns its index.
  uint32_t add_node(const geo::Pose2& p);
  /// Adds an edge with covariance cov (3x3 over x, y, theta in from's frame; positive definite).
  /// Returns false (and adds nothing) for an unknown node or a covariance that is not.
  bool add_edge(uint32_t from, uint32_t to, const geo::Pose2& relative, const Eigen::Matrix3d& cov,
                bool robust);
  size_t nodes() const { return poses_.size(); }
  const std::vector<GraphEdge>& edges() const { return edges_; }
  const geo::Pose2& pose(uint32_t i) const { return poses_[i]; }
  void set_pose(uint32_t i, const geo::Pose2& p) { poses_[i] = p; }
  /// Optimises every node but `fixed` (at most max_iterations Levenberg-Marquardt steps, one
  /// thread). The poses are updated only when the solve succeeds.
  GraphSolveResult optimize(uint32_t fixed, int max_iterations = 50);
  /// Half the sum of squared whitened residuals at the current poses (robust edges unweighted).
  double cost() const;

 private:
  std::vector<geo::Pose2> poses_;
  std::vector<GraphEdge> edges_;
};

}  // namespace hm::slam
