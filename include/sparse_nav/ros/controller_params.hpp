#pragma once
// Parameters of the sparse_nav/Controller nodelet (config/controller.yaml lists them all with
// their defaults). Errors are values naming the parameter.

#include <ros/node_handle.h>

#include <string>

#include "sparse_nav/core/control/goal_supervisor.hpp"
#include "sparse_nav/core/control/two_stage_controller.hpp"

namespace sparse_nav::ros_params {

struct ControllerNodeParams {
  core::control::TwoStageControllerConfig controller;
  core::control::SafetyConfig safety;
  core::control::SupervisorConfig supervisor;
  std::string map_frame = "map";
  std::string base_frame = "base_link";
  double control_rate = 20.0;  ///< Hz, cmd_vel is published at this rate (ROS time)
  double pose_timeout = 0.5;   ///< s: a map -> base_link tf older than this is stale: stop
  double scan_timeout = 0.5;   ///< s: no scan for this long while moving: stop (0: no check)
  double plan_timeout = 5.0;   ///< s to wait for make_plan
  double max_plan_age = 0.0;   ///< s: a `plan` older than this when it arrives is refused (0: any)
  bool use_scan = true;        ///< the laser safety stop (needs `scan`)
};

/// Fills `params` from the private node handle. The controller's fields are named as in the
/// core structs: follower/{desired_linear_velocity, lookahead_time, ...}, regulator/{k_rho,
/// k_alpha, k_beta, require_strong_stability, allow_reverse}, limits/{max_linear_velocity, ...},
/// switch_in_distance, ..., safety/{robot_radius, ...}, supervisor/{progress_timeout, ...}, and
/// map_frame, base_frame, control_rate, pose_timeout, scan_timeout, plan_timeout, max_plan_age,
/// use_scan. Then validates (the polar law's stability conditions included). Returns "" or a
/// message starting with the parameter's name.
std::string loadControllerParams(const ros::NodeHandle& nh, ControllerNodeParams& params);

/// One "name: value" per line, for logging the effective configuration once.
std::string describe(ControllerNodeParams& params);

}  // namespace sparse_nav::ros_params
