// Batch loop closure over a whole run (see batch_loop_closure.hpp for the method).

#include "sparse_nav/core/slam/backend/batch_loop_closure.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "sparse_nav/core/common/scan_points.hpp"
#include "sparse_nav/core/slam/backend/loop_graph.hpp"
#include "sparse_nav/core/slam/backend/pose_graph.hpp"
#include "sparse_nav/core/slam/backend/registration_information.hpp"
#include "sparse_nav/core/slam/icp_targets.hpp"
#include "sparse_nav/core/slam/nearest_point_field.hpp"
#include "sparse_nav/core/slam/odometry_motion_model.hpp"
#include "sparse_nav/core/slam/sparse_point_map.hpp"

namespace sparse_nav::core {

std::string BatchLoopClosureConfig::validate() const {
  if (!(submap_travel > 0.0)) return "batch submap_travel must be > 0";
  if (!(submap_voxel > 0.0)) return "batch submap_voxel must be > 0";
  if (!(submap_range > 0.0)) return "batch submap_range must be > 0";
  if (!(submap_range_quantile >= 0.0 && submap_range_quantile <= 1.0))
    return "batch submap_range_quantile must be in [0, 1]";
  if (!(submap_range_max >= submap_range)) return "batch submap_range_max must be >= submap_range";
  if (!(submap_resolution > 0.0) || submap_resolution > 0.5)
    return "batch submap_resolution must be in (0, 0.5] m";
  if (!(loop_min_travel > 0.0)) return "batch loop_min_travel must be > 0";
  if (!(loop_search_radius > 0.0) || !(loop_max_search_radius >= loop_search_radius))
    return "batch loop_search_radius must be > 0 and <= loop_max_search_radius";
  if (!(loop_drift_per_metre >= 0.0)) return "batch loop_drift_per_metre must be >= 0";
  if (!(loop_window_xy_min > 0.0) || !(loop_window_xy_max >= loop_window_xy_min))
    return "batch loop_window_xy_min must be > 0 and <= loop_window_xy_max";
  if (!(loop_window_yaw > 0.0)) return "batch loop_window_yaw must be > 0";
  if (!(loop_node_stride >= 0.0)) return "batch loop_node_stride must be >= 0";
  if (online_corroboration < 1 || online_corroboration > 1000)
    return "batch online_corroboration must be in [1, 1000]";
  if (!(online_research_moved > 0.0)) return "batch online_research_moved must be > 0 m";
  if (loop_candidates_per_scan < 1) return "batch loop_candidates_per_scan must be >= 1";
  if (!(loop_min_score >= 0.0 && loop_min_score <= 1.0))
    return "batch loop_min_score must be in [0, 1]";
  if (!(loop_min_inlier_ratio >= 0.0 && loop_min_inlier_ratio <= 1.0))
    return "batch loop_min_inlier_ratio must be in [0, 1]";
  if (!(loop_max_rms > 0.0)) return "batch loop_max_rms must be > 0";
  if (!(loop_min_degeneracy >= 0.0 && loop_min_degeneracy <= 1.0))
    return "batch loop_min_degeneracy must be in [0, 1]";
  if (!(sequential_sigma_xy > 0.0) || !(sequential_sigma_yaw > 0.0) ||
      !(sequential_sigma_xy_per_metre >= 0.0) || !(sequential_sigma_yaw_per_metre >= 0.0))
    return "batch sequential sigmas must be > 0 (per-metre terms >= 0)";
  if (!(sequential_travel > 0.0)) return "batch sequential_travel must be > 0";
  if (!(sequential_retry_travel >= 0.0))
    return "batch sequential_retry_travel must be >= 0 (<= sequential_travel: no retry)";
  if (!(sequential_min_inlier_ratio >= 0.0 && sequential_min_inlier_ratio <= 1.0))
    return "batch sequential_min_inlier_ratio must be in [0, 1]";
  if (!(sequential_max_rms > 0.0)) return "batch sequential_max_rms must be > 0";
  if (!(sequential_information.effective_points > 0.0) ||
      !(sequential_information.sigma_min > 0.0) || !(sequential_information.floor_xy >= 0.0) ||
      !(sequential_information.floor_yaw >= 0.0))
    return "batch sequential_information: effective_points, sigma_min > 0, floors >= 0";
  if (!(unregistered_sigma_scale >= 1.0)) return "batch unregistered_sigma_scale must be >= 1";
  if (!(loop_sigma_xy > 0.0) || !(loop_sigma_yaw > 0.0)) return "batch loop sigmas must be > 0";
  if (!(loop_huber >= 0.0)) return "batch loop_huber must be >= 0";
  if (!(loop_max_chi > 0.0)) return "batch loop_max_chi must be > 0";
  if (!(loop_agree_chi >= 0.0)) return "batch loop_agree_chi must be >= 0 (0: always correct)";
  if (rounds < 1 || rounds > 20) return "batch rounds must be in [1, 20]";
  if (!(keyframe_distance >= 0.0) || !(keyframe_yaw >= 0.0))
    return "batch keyframe_distance and keyframe_yaw must be >= 0";
  if (!(odom_alpha1 >= 0.0) || !(odom_alpha2 >= 0.0) || !(odom_alpha3 >= 0.0) ||
      !(odom_alpha4 >= 0.0))
    return "batch odom_alpha1..4 must be >= 0";
  if (!(odom_sigma_min_xy > 0.0) || !(odom_sigma_min_yaw > 0.0))
    return "batch odom_sigma_min_xy/yaw must be > 0";
  if (std::string p = icp.validate(); !p.empty()) return p;
  return search.validate();
}

namespace {

BatchLoopClosureResult runLoopGraph(std::vector<BatchScan>& keyframes,
                                    const BatchLoopClosureConfig& config) {
  LoopGraph graph(config);
  for (BatchScan& k : keyframes) graph.addKeyframe(std::move(k));
  return graph.runBatch();
}

}  // namespace

BatchLoopClosureResult closeLoopsBatch(const std::vector<BatchScan>& scans,
                                       const BatchLoopClosureConfig& config) {
  if (const std::string p = config.validate(); !p.empty()) throw std::invalid_argument(p);
  if (scans.size() < 2) {
    BatchLoopClosureResult r;
    for (const auto& s : scans) r.poses.push_back(s.pose);
    return r;
  }
  // The graph's nodes are keyframes: a scan every keyframe_distance / keyframe_yaw of motion.
  // Scans in between ride on the keyframe before them with the front end's relative pose.
  // Per-edge error floors then count per keyframe, not per scan: at 40 Hz, 2 cm apart, a floor
  // per scan would make the registrations' sum weaker than the odometry's.
  std::vector<std::size_t> keyframe_of(scans.size(), 0);
  std::vector<BatchScan> keyframes;
  std::vector<std::size_t> keyframe_scan;
  // An odometry restart between two keyframes (at either scan or between them) breaks the
  // odometry edge between them: their readings are in different odometry frames.
  bool restart_pending = false;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    restart_pending = restart_pending || scans[k].odometry_restart;
    // The last scan too, so that the graph spans the whole run; a registered scan where the
    // odometry restarts (a new session) too.
    const bool key = keyframes.empty() || k + 1 == scans.size() ||
                     isKeyframe(scans[keyframe_scan.back()].pose, scans[k], config) ||
                     (scans[k].odometry_restart && scans[k].registered);
    if (key) {
      keyframes.push_back(scans[k]);
      keyframes.back().odometry_restart = restart_pending && keyframes.size() > 1;
      restart_pending = false;
      keyframe_scan.push_back(k);
    }
    keyframe_of[k] = keyframes.size() - 1;
  }
  BatchLoopClosureResult r =
      keyframes.size() < 2 ? BatchLoopClosureResult{} : runLoopGraph(keyframes, config);
  if (keyframes.size() < 2)
    for (const auto& kf : keyframes) r.poses.push_back(kf.pose);
  for (BatchLoop& l : r.loops) {
    l.from = static_cast<int>(keyframe_scan[static_cast<std::size_t>(l.from)]);
    l.to = static_cast<int>(keyframe_scan[static_cast<std::size_t>(l.to)]);
  }
  r.keyframes = static_cast<int>(keyframes.size());
  std::vector<Pose2> poses(scans.size());
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const std::size_t f = keyframe_of[k];
    poses[k] = r.poses[f] * Pose2::between(scans[keyframe_scan[f]].pose, scans[k].pose);
  }
  r.poses = std::move(poses);
  return r;
}

}  // namespace sparse_nav::core
