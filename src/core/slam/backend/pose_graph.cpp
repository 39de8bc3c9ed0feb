#include "sparse_nav/core/slam/backend/pose_graph.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <cmath>
#include <stdexcept>

namespace sparse_nav::core {
namespace {

/// Huber weight for a Mahalanobis distance (sqrt of chi2).
double huberWeight(double chi2, double delta) {
  if (delta <= 0.0) return 1.0;
  const double d = std::sqrt(chi2);
  return d <= delta ? 1.0 : delta / d;
}

}  // namespace

int PoseGraph2::addNode(const Pose2& pose) {
  nodes_.push_back(pose);
  return static_cast<int>(nodes_.size()) - 1;
}

void PoseGraph2::addEdge(const PoseGraphEdge& edge) {
  const int n = static_cast<int>(nodes_.size());
  if (edge.from < 0 || edge.to < 0 || edge.from >= n || edge.to >= n || edge.from == edge.to)
    throw std::out_of_range("pose graph edge between invalid nodes");
  edges_.push_back(edge);
}

void PoseGraph2::clear() {
  nodes_.clear();
  edges_.clear();
}

Eigen::Vector3d PoseGraph2::edgeError(const PoseGraphEdge& e) const {
  const Pose2 rel = Pose2::between(nodes_[e.from], nodes_[e.to]);
  const Pose2 err = e.measurement.inverse() * rel;
  return {err.x, err.y, err.yaw};
}

double PoseGraph2::chi2() const {
  double sum = 0.0;
  for (const auto& e : edges_) {
    const Eigen::Vector3d r = edgeError(e);
    sum += r.dot(e.information * r);
  }
  return sum;
}

PoseGraphResult PoseGraph2::optimize(int max_iterations, double min_step) {
  PoseGraphResult result;
  result.initial_chi2 = chi2();
  result.final_chi2 = result.initial_chi2;
  const int n = static_cast<int>(nodes_.size());
  if (n < 2 || edges_.empty()) {
    result.converged = true;
    return result;
  }
  // Variables: nodes 1..n-1 (node 0 fixed), 3 each.
  const int dim = 3 * (n - 1);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(edges_.size() * 36 + dim);
  Eigen::VectorXd b(dim);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  bool pattern_analyzed = false;
  Eigen::SparseMatrix<double> h(dim, dim);

  for (int it = 0; it < max_iterations; ++it) {
    triplets.clear();
    b.setZero();
    for (const auto& e : edges_) {
      const Pose2& xi = nodes_[e.from];
      const Pose2& xj = nodes_[e.to];
      const Eigen::Matrix2d ri = xi.rotation();
      const Eigen::Matrix2d rz = e.measurement.rotation();
      const Eigen::Vector2d dt = xj.translation() - xi.translation();
      Eigen::Matrix2d dri;  // d R_i^T / d theta_i
      const double c = std::cos(xi.yaw), s = std::sin(xi.yaw);
      dri << -s, c, -c, -s;
      Eigen::Matrix3d a = Eigen::Matrix3d::Zero(), bj = Eigen::Matrix3d::Zero();
      a.topLeftCorner<2, 2>() = -rz.transpose() * ri.transpose();
      a.topRightCorner<2, 1>() = rz.transpose() * dri * dt;
      a(2, 2) = -1.0;
      bj.topLeftCorner<2, 2>() = rz.transpose() * ri.transpose();
      bj(2, 2) = 1.0;
      const Eigen::Vector3d r = edgeError(e);
      const double w = huberWeight(r.dot(e.information * r), e.huber_delta);
      const Eigen::Matrix3d omega = w * e.information;
      const int vi = e.from - 1, vj = e.to - 1;  // -1: the fixed node
      const Eigen::Matrix3d hii = a.transpose() * omega * a;
      const Eigen::Matrix3d hij = a.transpose() * omega * bj;
      const Eigen::Matrix3d hjj = bj.transpose() * omega * bj;
      auto add = [&](int bi, int bjx, const Eigen::Matrix3d& m) {
        for (int r0 = 0; r0 < 3; ++r0)
          for (int c0 = 0; c0 < 3; ++c0)
            triplets.emplace_back(3 * bi + r0, 3 * bjx + c0, m(r0, c0));
      };
      if (vi >= 0) {
        add(vi, vi, hii);
        b.segment<3>(3 * vi) += a.transpose() * omega * r;
      }
      if (vj >= 0) {
        add(vj, vj, hjj);
        b.segment<3>(3 * vj) += bj.transpose() * omega * r;
      }
      if (vi >= 0 && vj >= 0) {
        add(vi, vj, hij);
        add(vj, vi, hij.transpose());
      }
    }
    // A tiny damping keeps nodes without constraints (should not happen) solvable.
    for (int d = 0; d < dim; ++d) triplets.emplace_back(d, d, 1e-9);
    h.setFromTriplets(triplets.begin(), triplets.end());
    if (!pattern_analyzed) {
      solver.analyzePattern(h);
      pattern_analyzed = true;
    }
    solver.factorize(h);
    if (solver.info() != Eigen::Success) break;
    const Eigen::VectorXd dx = -solver.solve(b);
    if (!dx.allFinite()) break;
    for (int k = 1; k < n; ++k) {
      Pose2& p = nodes_[k];
      p.x += dx[3 * (k - 1)];
      p.y += dx[3 * (k - 1) + 1];
      p.yaw = normalizeAngle(p.yaw + dx[3 * (k - 1) + 2]);
    }
    result.iterations = it + 1;
    if (dx.lpNorm<Eigen::Infinity>() < min_step) {
      result.converged = true;
      break;
    }
  }
  result.final_chi2 = chi2();
  return result;
}

}  // namespace sparse_nav::core
