#pragma once
// The keyframe pose graph of the loop closure and its rules, in steps: the batch pass
// (closeLoopsBatch, batch_loop_closure.hpp) runs them over a whole run, the online back end
// (online_back_end.hpp) one keyframe at a time while the robot maps. One set of rules for both:
//   - sequentialEdge(k): keyframe k registered again against the keyframes of the
//     sequential_travel metres before it, as placed by an estimate;
//   - findLoops(first, last): the keyframes of [first, last) that are due (every
//     loop_node_stride of travel) look for loops among the earlier keyframes far back in travel
//     and near in the estimate; a match is verified (correlative score, ICP inliers, RMS,
//     degeneracy, ICP moved little from the search) before it becomes a loop;
//   - optimizeWithoutOutliers(): the graph solved from the front end's poses with a Huber kernel
//     on the loops; loops that still disagree are dropped and the graph solved again;
//   - largestLoopChi(poses): the agreement test (a run whose loops agree with its poses keeps
//     them, BatchLoopClosureConfig::loop_agree_chi).
// The method and its references are in batch_loop_closure.hpp.

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <unordered_set>
#include <vector>

#include "sparse_nav/core/slam/backend/batch_loop_closure.hpp"
#include "sparse_nav/core/slam/backend/pose_graph.hpp"

namespace sparse_nav::core {

/// The graph's nodes: a registered scan keyframe_distance or keyframe_yaw of motion from the last
/// keyframe (a rejected scan's pose is the front end's prior, not a match).
bool isKeyframe(const Pose2& last_keyframe, const BatchScan& scan,
                const BatchLoopClosureConfig& config);

class LoopGraph {
 public:
  /// `config` must be valid (BatchLoopClosureConfig::validate).
  explicit LoopGraph(const BatchLoopClosureConfig& config) : config_(config) {}

  /// Appends a keyframe. scan.pose is its front-end pose (the chain the sequential fallbacks
  /// and the solve start from); its estimate starts where the previous keyframe's estimate
  /// carries it (the front end's relative pose). Its sequential edge is the front end's relative
  /// pose until sequentialEdge() registers it.
  void addKeyframe(BatchScan scan);
  std::size_t size() const { return scans_.size(); }

  /// The batch pass's rounds over every keyframe (closeLoopsBatch's graph, its result per
  /// keyframe).
  BatchLoopClosureResult runBatch();

  /// Keyframe k >= 1's sequential edge, registered against its predecessors as `placed`.
  void sequentialEdge(std::size_t k, const std::vector<Pose2>& placed,
                      BatchLoopClosureResult& stats);
  /// Every sequential edge, against `placed`.
  void sequentialEdges(const std::vector<Pose2>& placed, BatchLoopClosureResult& stats);
  /// The keyframes of [first, last) due for a loop search (next_query: the travel at which the
  /// next one is due, carried between calls) look for loops; returns the loops added.
  int findLoops(std::size_t first, std::size_t last, double& next_query,
                BatchLoopClosureResult& stats);
  /// Solves the graph, dropping the loops the optimum disagrees with; the estimate becomes the
  /// optimum.
  void optimizeWithoutOutliers(BatchLoopClosureResult& stats);
  /// The largest Mahalanobis distance of a loop's measurement from `poses` (one per keyframe).
  double largestLoopChi(const std::vector<Pose2>& poses) const;
  /// Each loop's (loops() order) Mahalanobis distance from `poses`.
  std::vector<double> loopChi(const std::vector<Pose2>& poses) const;

  /// The odometry edges' motion model from now on (the front end's estimate of it).
  void setOdometryAlphas(const OdometryNoiseAlphas& a) {
    config_.odom_alpha1 = a.alpha1;
    config_.odom_alpha2 = a.alpha2;
    config_.odom_alpha3 = a.alpha3;
    config_.odom_alpha4 = a.alpha4;
  }
  const std::vector<Pose2>& front() const { return front_; }
  const std::vector<Pose2>& estimate() const { return estimate_; }
  void setEstimate(std::vector<Pose2> estimate) { estimate_ = std::move(estimate); }
  const std::vector<BatchLoop>& loops() const { return loops_; }
  const std::vector<double>& travel() const { return travel_; }
  const BatchScan& keyframe(std::size_t k) const { return scans_[k]; }

 private:
  struct Submap;
  std::unique_ptr<Submap> loopSubmap(int i) const;
  std::unique_ptr<Submap> buildSubmap(int i, const std::vector<int>& order,
                                      const std::vector<Pose2>& placed, double range,
                                      bool with_scores) const;
  bool match(const Submap& sm, int i, int j, Pose2& measured) const;
  Eigen::Matrix3d loopInformation() const;
  Eigen::Matrix3d odometryInformation(const Pose2& inc) const;
  PoseGraph2 buildGraph();
  static long long key(int i, int j) { return static_cast<long long>(i) * 1000000LL + j; }

  BatchLoopClosureConfig config_;
  std::vector<BatchScan> scans_;
  std::vector<double> travel_;
  std::vector<double> reach_;  ///< per keyframe: the submap range its scan calls for (m)
  std::vector<Pose2> front_, estimate_;
  std::vector<Pose2> seq_measurement_;  ///< per keyframe k >= 1: pose of k in the frame of k - 1
  std::vector<Eigen::Matrix3d> seq_information_;
  std::vector<BatchLoop> loops_;
  std::size_t odometry_edges_ = 0;       ///< in the last graph built (they precede the loops)
  std::unordered_set<long long> tried_;  ///< pairs already matched
  int solves_ = 0;                       ///< optimizeWithoutOutliers calls (stats' initial_chi2)
};

}  // namespace sparse_nav::core
