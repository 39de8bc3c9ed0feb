#pragma once
// A 2D pose graph and its Gauss-Newton optimiser, for loop closure: nodes are scan poses, edges
// relative-pose measurements with an information matrix. The error of edge (i, j, Z) is
// e = t2v(Z^-1 (X_i^-1 X_j)) and the Jacobians are those of Grisetti, Kümmerle, Stachniss and
// Burgard, "A tutorial on graph-based SLAM" (IEEE ITS Magazine 2010), section IV. Node 0 is held
// fixed (the map frame). Edges may carry a Huber kernel so that one wrong loop closure cannot
// pull the whole map apart.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"

namespace sparse_nav::core {

struct PoseGraphEdge {
  int from = 0;
  int to = 0;
  Pose2 measurement;  ///< pose of `to` in the frame of `from`
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();  ///< in (x, y, yaw) of the error
  double huber_delta = 0.0;  ///< > 0: Huber kernel on the Mahalanobis distance
};

struct PoseGraphResult {
  int iterations = 0;
  double initial_chi2 = 0.0;
  double final_chi2 = 0.0;
  bool converged = false;
};

class PoseGraph2 {
 public:
  int addNode(const Pose2& pose);
  void addEdge(const PoseGraphEdge& edge);  ///< throws std::out_of_range on a bad node index
  std::size_t numNodes() const { return nodes_.size(); }
  const std::vector<PoseGraphEdge>& edges() const { return edges_; }
  const std::vector<Pose2>& nodes() const { return nodes_; }
  void setNode(int i, const Pose2& pose) { nodes_[i] = pose; }
  void clear();

  /// Weighted squared error of every edge at the current node poses.
  double chi2() const;
  /// Error vector of one edge at the current node poses.
  Eigen::Vector3d edgeError(const PoseGraphEdge& e) const;

  /// Gauss-Newton with a sparse Cholesky solve; node 0 fixed. Nodes are updated in place.
  PoseGraphResult optimize(int max_iterations = 10, double min_step = 1e-6);

 private:
  std::vector<Pose2> nodes_;
  std::vector<PoseGraphEdge> edges_;
};

}  // namespace sparse_nav::core
