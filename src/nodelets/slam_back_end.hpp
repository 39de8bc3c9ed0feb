#pragma once
// The Slam nodelet's online loop closure (loop_closure: true): a worker thread that feeds the
// recorded scans to core::OnlineBackEnd (the batch pass's rules, one keyframe at a time),
// solves, and when the loops disagree with the poses the front end has, rebuilds the map at the
// corrected poses and hands it to the nodelet; then publishes ~graph (visualization_msgs/
// MarkerArray: keyframes, sequential edges, loop edges) and ~corrections.
//
// The nodelet keeps its lock and its state; this class reaches them only through the two hooks,
// each called by the worker with the nodelet's lock held by the hook itself:
//   snapshot(): copies the record (shared scans), the map generation and the front end's
//               odometry noise;
//   apply():    the rebuilt map and the generation it was built for; adopts it (the scans of
//               the meantime, tracking on) unless the map was reset or replaced since.
// The worker runs one iteration at a time under `exclusive` (the nodelet's ~optimize mutex), so
// ~optimize and an online correction never interleave; ~optimize then calls rebase().

#include <ros/ros.h>

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "sparse_nav/core/slam/backend/batch_pass.hpp"
#include "sparse_nav/core/slam/backend/online_back_end.hpp"
#include "sparse_nav/core/slam/mapper.hpp"

namespace sparse_nav {

class SlamBackEnd {
 public:
  struct Snapshot {
    core::BatchPass record;
    std::uint64_t generation = 0;
    core::OdometryNoiseAlphas noise;
    bool usable = false;  ///< false: nothing to do (not mapping, record does not cover the map)
  };
  /// What apply() did: the correction of the map frame and the base pose before it.
  struct Applied {
    core::Pose2 correction;
    core::Pose2 base_before;
    std::size_t map_points = 0;
  };
  struct Hooks {
    std::function<Snapshot()> snapshot;
    std::function<std::optional<Applied>(core::BatchPassResult&, std::uint64_t)> apply;
  };

  /// Starts the worker. `pnh`: the nodelet's private handle (~graph, ~corrections).
  SlamBackEnd(const core::BatchLoopClosureConfig& config, const core::MapperConfig& mapper,
              const std::string& map_frame, ros::NodeHandle& pnh, std::mutex& exclusive,
              Hooks hooks);
  ~SlamBackEnd();  ///< stops and joins the worker
  SlamBackEnd(const SlamBackEnd&) = delete;
  SlamBackEnd& operator=(const SlamBackEnd&) = delete;

  /// A scan was recorded: wake the worker (cheap; from the scan callback).
  void notify();
  /// The record's poses were replaced (~optimize adopted a batch pass); with `exclusive` held.
  void rebase(const std::vector<core::Pose2>& poses, std::uint64_t generation);
  /// One line of the worker's timing so far (loop searches, solves, corrections, busy time);
  /// with `exclusive` held (or from the worker).
  std::string summary() const;

 private:
  void run();
  void iterate();
  void publishGraph();
  void report(const core::OnlineSolve& solve, const Applied& applied, double rebuild_ms);

  core::BatchLoopClosureConfig config_;
  core::MapperConfig mapper_config_;
  std::string map_frame_;
  std::mutex& exclusive_;
  Hooks hooks_;
  ros::Publisher graph_pub_, corrections_pub_;

  // Owned by the worker (and by rebase() under exclusive_).
  std::unique_ptr<core::OnlineBackEnd> back_;
  std::uint64_t generation_ = 0;
  std::size_t graph_published_loops_ = 0, graph_published_keyframes_ = 0;
  double rebuild_ms_sum_ = 0.0, rebuild_ms_max_ = 0.0;
  double busy_ms_ = 0.0;  ///< wall time in iterations
  std::size_t iterations_ = 0;

  std::mutex wake_mutex_;  ///< guards the two flags below
  std::condition_variable wake_;
  bool pending_ = false, stop_ = false;
  std::thread worker_;  ///< last: started when everything above exists
};

}  // namespace sparse_nav
