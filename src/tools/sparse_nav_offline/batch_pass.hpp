#pragma once
// The batch loop closure of a whole mapping run, as `map` and `simmap` run it: record every scan
// with the front end's result, then correct the trajectory (core/batch_loop_closure.hpp) and
// rebuild the map at the corrected poses.

#include <memory>
#include <optional>
#include <vector>

#include "sparse_nav/core/batch_loop_closure.hpp"
#include "sparse_nav/core/mapper.hpp"

namespace sparse_nav::offline {

struct BatchPassResult {
  core::BatchLoopClosureResult result;
  double ms = 0.0;          ///< loop search and optimisation
  double rebuild_ms = 0.0;  ///< the map rebuilt at the corrected poses
  std::unique_ptr<core::Mapper> map;
};

class BatchPass {
 public:
  explicit BatchPass(const core::BatchLoopClosureConfig& config = {}) : config_(config) {}

  /// After mapper.processScan(scan, odometry) returned `update`.
  void record(const core::LaserScan& scan, const core::ScanUpdate& update,
              const std::optional<core::Pose2>& odometry, const core::Mapper& mapper);
  std::size_t size() const { return scans_.size(); }

  /// Corrects the recorded run and rebuilds its map with `config` (the front end's). `noise`:
  /// the front end's odometry noise estimate, for the odometry edges (else the batch config's).
  BatchPassResult run(const core::MapperConfig& config,
                      const core::OdometryNoiseAlphas* noise = nullptr) const;

 private:
  core::BatchLoopClosureConfig config_;
  std::vector<core::LaserScan> scans_;
  std::vector<core::BatchScan> batch_scans_;
};

}  // namespace sparse_nav::offline
