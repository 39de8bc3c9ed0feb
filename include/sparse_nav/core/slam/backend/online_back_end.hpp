#pragma once
// The online back end: the batch pass's loop closure (loop_graph.hpp, batch_loop_closure.hpp)
// run one keyframe at a time while the robot maps. Same keyframes, same loop candidates, same
// verification, same outlier rejection and the same agreement test: a run whose loops agree
// with the poses the front end already has keeps them; a loop that a self-similar corridor makes
// look right but the others contradict is dropped.
//
//   core::OnlineBackEnd back(config);
//   for (each scan k, in order, its pose in the front end's current frame)
//     back.addScan(scan_k);                 // a keyframe: registered, looks for loops (heavy)
//   if (back.solve().correct) {              // loops that disagree with the applied poses
//     poses = back.correctedPoses(current);  // per scan; rebuild the map at them
//     back.markApplied();                    // the front end now uses them
//   }
//
// Not thread-safe and heavy (ICP, correlative search, the graph solve): one worker thread owns
// it (the Slam nodelet's), never the scan callback.
//
// Frames: the front end's poses change frame each time a correction is applied. The back end
// keeps, per keyframe, the pose the front end has for it now (`applied`), and takes a new
// scan's motion relative to the last keyframe in that frame, so its own chain of front-end
// poses (what the graph starts from, as the batch pass's) stays one consistent chain.

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "sparse_nav/core/slam/backend/batch_loop_closure.hpp"
#include "sparse_nav/core/slam/backend/loop_graph.hpp"

namespace sparse_nav::core {

struct OnlineSolve {
  bool solved = false;   ///< loops were added since the last solve: the graph was solved
  bool correct = false;  ///< the loops disagree with the applied poses: a correction is due
  /// They disagree, but from fewer than online_corroboration keyframes' searches: no correction
  /// yet (the loops stay in the graph and count again at the next solve).
  bool awaiting_corroboration = false;
  int corroborating = 0;  ///< distinct searching keyframes among the disagreeing loops
  int loops = 0;          ///< loops in the graph after the solve
  int keyframes = 0;
  double chi = 0.0;  ///< the largest loop's Mahalanobis distance from the applied poses
  double ms = 0.0;   ///< the solve (with the sequential re-registrations)
};

/// Worker timing, wall ms.
struct OnlineBackEndStats {
  std::size_t scans = 0, keyframes = 0;
  std::size_t loop_searches = 0;    ///< keyframes that searched for loops
  std::size_t loop_researches = 0;  ///< searches again after a correction moved the keyframe
  double loop_search_ms = 0.0;      ///< total over those searches (sequential edge included)
  double loop_search_ms_max = 0.0;
  std::size_t solves = 0;
  double solve_ms = 0.0, solve_ms_max = 0.0;
  std::size_t corrections = 0;
  BatchLoopClosureResult counts;  ///< candidates, matched, sequential fallbacks so far
};

class OnlineBackEnd {
 public:
  /// Throws std::invalid_argument on an invalid config.
  explicit OnlineBackEnd(const BatchLoopClosureConfig& config);

  /// The next scan of the run (scan.pose in the front end's current frame). A keyframe (the
  /// batch pass's rule) joins the graph: registered against its predecessors and, every
  /// loop_node_stride of travel, matched against the earlier keyframes in reach.
  void addScan(const BatchScan& scan);
  /// Solves the graph when loops were added since the last solve (the batch pass's outlier
  /// rejection, then the sequential edges registered again against the optimum and solved
  /// again); `correct` when the loops disagree with the applied poses (loop_agree_chi).
  OnlineSolve solve();
  /// Every scan's pose (scans() of them) from the graph's estimate: a scan rides on its
  /// keyframe with its offset to it in `current` (the front end's poses now, one per scan).
  std::vector<Pose2> correctedPoses(const std::vector<Pose2>& current) const;
  /// The front end took correctedPoses(): the estimate is the applied pose from now on.
  void markApplied();
  /// The front end's poses were replaced from elsewhere (the batch pass, ~optimize): each
  /// keyframe takes its scan's pose of `poses` (one per scan) as applied and as estimate.
  void rebase(const std::vector<Pose2>& poses);

  /// The odometry edges take the front end's noise estimate from the next solve on (as
  /// BatchPass::run's `noise`).
  void setOdometryNoise(const OdometryNoiseAlphas& noise) { graph_.setOdometryAlphas(noise); }

  std::size_t scans() const { return keyframe_of_.size(); }
  const LoopGraph& graph() const { return graph_; }
  /// The graph's estimate of keyframe k (what correctedPoses uses).
  const std::vector<Pose2>& estimate() const { return graph_.estimate(); }
  /// Scan index of keyframe k.
  const std::vector<std::size_t>& keyframeScans() const { return keyframe_scan_; }
  const OnlineBackEndStats& stats() const { return stats_; }
  const BatchLoopClosureConfig& config() const { return config_; }

 private:
  BatchLoopClosureConfig config_;
  LoopGraph graph_;
  std::vector<Pose2> applied_;              ///< per keyframe: the front end's pose now
  std::vector<std::size_t> keyframe_scan_;  ///< per keyframe: its scan index
  std::vector<std::uint32_t> keyframe_of_;  ///< per scan: the keyframe it rides on
  double next_query_ = 0.0;                 ///< travel at which the next loop search is due
  /// The keyframes that searched for loops, each with its estimate at its last search.
  std::vector<std::pair<std::size_t, Pose2>> searched_at_;
  std::size_t loops_at_solve_ = 0;    ///< loops in the graph after the last solve
  std::size_t matched_at_solve_ = 0;  ///< loops matched before the last solve
  OnlineBackEndStats stats_;
};

}  // namespace sparse_nav::core
