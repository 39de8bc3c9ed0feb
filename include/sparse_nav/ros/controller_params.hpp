#pragma once
// Parameters of the sparse_nav/Controller nodelet (config/controller.yaml lists them all with
// their defaults). Errors are values naming the parameter.

#include <ros/node_handle.h>

#include <string>

#include "sparse_nav/core/control/navigation_executor.hpp"

namespace sparse_nav::ros_params {

struct ControllerNodeParams {
  /// The control law, safety stop, supervision, recovery ladder, rates and timeouts.
  core::control::NavigationExecutorConfig navigation;
  std::string map_frame = "map";
  std::string base_frame = "base_link";
  double plan_timeout = 5.0;  ///< s to wait for make_plan
  double max_plan_age = 0.0;  ///< s: a `plan` older than this when it arrives is refused (0: any)
};

/// Fills `params` from the private node handle. The controller's fields are named as in the
/// core structs: follower/{desired_linear_velocity, lookahead_time, ...}, regulator/{k_rho,
/// k_alpha, k_beta, require_strong_stability, allow_reverse}, limits/{max_linear_velocity, ...},
/// switch_in_distance, ..., safety/{robot_radius, ...}, supervisor/{progress_timeout, ...},
/// recovery/{wait_time, backup_distance, ...}, and
/// map_frame, base_frame, control_rate, pose_timeout, scan_timeout, plan_timeout, max_plan_age,
/// use_scan. Then validates (the polar law's stability conditions included). Returns "" or a
/// message starting with the parameter's name.
std::string loadControllerParams(const ros::NodeHandle& nh, ControllerNodeParams& params);

/// One "name: value" per line, for logging the effective configuration once.
std::string describe(ControllerNodeParams& params);

}  // namespace sparse_nav::ros_params
