#pragma once
// Parameters of the sparse_nav/Planner nodelet: the core planner config plus the ROS-side
// settings, and the named places (`rosparam load config/places.yaml` into the nodelet's
// namespace gives `~places/NAME: [x, y, yaw]`). Errors are values naming the parameter.

#include <ros/node_handle.h>

#include <map>
#include <string>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/planner/live_obstacle_planner.hpp"
#include "sparse_nav/core/planner/live_obstacles.hpp"
#include "sparse_nav/core/planner/voronoi_planner.hpp"

namespace sparse_nav::ros_params {

/// Where the planner takes its Voronoi sites from.
enum class PlannerSites {
  kAuto,       ///< map_points when any have arrived, else the occupancy grid
  kMapPoints,  ///< the SLAM's sparse points (sensor_msgs/PointCloud2 `map_points`)
  kOccupancy,  ///< occupied cells of `map` that touch free space (map_server maps)
};

struct PlannerNodeParams {
  core::VoronoiPlannerConfig planner;
  /// Safety margin (m) of the fallback graph used when no route keeps planner.safety_margin
  /// (core/planner/narrow_passages.hpp); in [0, safety_margin], equal to it = no fallback.
  double narrow_safety_margin = 0.0;  // config/planner.yaml: 0.05
  std::string map_frame = "map";
  std::string base_frame = "base_link";
  /// Where ~save_place writes the places (atomically); "" = ~save_place refuses.
  std::string places_file;
  PlannerSites sites = PlannerSites::kAuto;
  /// Plan only through cells the `map` grid shows free (observed free space). Without a grid
  /// the planner waits for one when true, and uses the convex hull alone when false.
  bool require_observed_free = true;
  double rebuild_period = 0.5;  ///< s between checks for a changed map (wall time)
  double tf_timeout = 0.2;      ///< s to wait for the robot pose / goal frame
  /// Markers of pruned edges are capped at this many (0: none), to keep rviz responsive.
  int max_pruned_markers = 20000;
  /// Live obstacles (returns on `points` the map does not explain) planned round; parameters
  /// under live_obstacles/ (config/planner.yaml).
  bool live_obstacles = true;
  core::LiveObstaclesConfig live;
  core::LiveObstaclePlannerConfig live_planner;
};

/// Fills `params` from the private node handle: robot_radius, safety_margin, free_sample_step,
/// max_connection_distance, max_connection_candidates, shortcut, map_frame, base_frame,
/// sites (auto|map_points|occupancy), require_observed_free, rebuild_period, tf_timeout,
/// max_pruned_markers. Returns "" or a message starting with the parameter's name.
std::string loadPlannerParams(const ros::NodeHandle& nh, PlannerNodeParams& params);

/// Reads `~places` (a dict NAME -> [x, y, yaw], m and rad, map frame) into `places`. A missing
/// `places` parameter gives an empty map; a malformed entry an error naming it.
std::string loadPlaces(const ros::NodeHandle& nh, std::map<std::string, core::Pose2>& places);

/// One line for the start-up log: the clearances, the sites, the frames and the places.
std::string describePlanner(const PlannerNodeParams& params,
                            const std::map<std::string, core::Pose2>& places);

}  // namespace sparse_nav::ros_params
