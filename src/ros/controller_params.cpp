#include "sparse_nav/ros/controller_params.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "sparse_nav/ros/params.hpp"

namespace sparse_nav::ros_params {

namespace {

std::vector<ParamEntry> table(ControllerNodeParams& p) {
  auto d = [](std::string n, double& v) { return ParamEntry{std::move(n), &v, nullptr, nullptr}; };
  auto b = [](std::string n, bool& v) { return ParamEntry{std::move(n), nullptr, nullptr, &v}; };
  auto& n = p.navigation;
  auto& c = n.controller;
  return {
      d("follower/desired_linear_velocity", c.follower.desired_linear_velocity),
      d("follower/lookahead_time", c.follower.lookahead_time),
      d("follower/min_lookahead", c.follower.min_lookahead),
      d("follower/max_lookahead", c.follower.max_lookahead),
      d("follower/regulated_min_radius", c.follower.regulated_min_radius),
      d("follower/clearance_distance", c.follower.clearance_distance),
      d("follower/clearance_gain", c.follower.clearance_gain),
      d("follower/approach_distance", c.follower.approach_distance),
      d("follower/min_approach_velocity", c.follower.min_approach_velocity),
      d("follower/min_regulated_velocity", c.follower.min_regulated_velocity),
      d("follower/rotate_to_heading_angle", c.follower.rotate_to_heading_angle),
      d("follower/rotate_gain", c.follower.rotate_gain),
      d("follower/progress_search_distance", c.follower.progress_search_distance),
      d("follower/max_chord_deviation", c.follower.max_chord_deviation),
      d("follower/min_chord_lookahead", c.follower.min_chord_lookahead),
      d("regulator/k_rho", c.regulator.k_rho),
      d("regulator/k_alpha", c.regulator.k_alpha),
      d("regulator/k_beta", c.regulator.k_beta),
      b("regulator/require_strong_stability", c.regulator.require_strong_stability),
      b("regulator/allow_reverse", c.regulator.allow_reverse),
      d("limits/max_linear_velocity", c.limits.max_linear_velocity),
      d("limits/max_reverse_velocity", c.limits.max_reverse_velocity),
      d("limits/max_angular_velocity", c.limits.max_angular_velocity),
      d("limits/max_linear_acceleration", c.limits.max_linear_acceleration),
      d("limits/max_angular_acceleration", c.limits.max_angular_acceleration),
      d("switch_in_distance", c.switch_in_distance),
      d("switch_out_distance", c.switch_out_distance),
      d("xy_tolerance", c.xy_tolerance),
      d("yaw_tolerance", c.yaw_tolerance),
      d("position_reached_fraction", c.position_reached_fraction),
      d("yaw_reached_fraction", c.yaw_reached_fraction),
      d("rotate_gain", c.rotate_gain),
      d("safety/robot_radius", n.safety.robot_radius),
      d("safety/footprint_margin", n.safety.footprint_margin),
      d("safety/stop_margin", n.safety.stop_margin),
      d("safety/min_check_distance", n.safety.min_check_distance),
      d("supervisor/progress_timeout", n.supervisor.progress_timeout),
      d("supervisor/progress_epsilon", n.supervisor.progress_epsilon),
      d("supervisor/yaw_weight", n.supervisor.yaw_weight),
      d("supervisor/blocked_timeout", n.supervisor.blocked_timeout),
      d("supervisor/replan_period", n.supervisor.replan_period),
      d("recovery/wait_time", n.recovery.wait_time),
      d("recovery/backup_distance", n.recovery.backup_distance),
      d("recovery/backup_speed", n.recovery.backup_speed),
      d("recovery/rotate_angle", n.recovery.rotate_angle),
      d("recovery/rotate_speed", n.recovery.rotate_speed),
      b("recovery/clear_obstacles", n.recovery.clear_obstacles),
      d("recovery/reset_after", n.recovery.reset_after),
      d("caution/distance", n.caution.distance),
      d("caution/max_speed", n.caution.max_speed),
      d("caution/timeout", n.caution.timeout),
      d("control_rate", n.control_rate),
      d("pose_timeout", n.pose_timeout),
      d("scan_timeout", n.scan_timeout),
      d("plan_timeout", p.plan_timeout),
      d("max_plan_age", p.max_plan_age),
      b("use_scan", n.use_scan),
  };
}

}  // namespace

std::string loadControllerParams(const ros::NodeHandle& nh, ControllerNodeParams& p) {
  if (std::string error = loadTable(nh, table(p)); !error.empty()) return error;
  for (const std::string& error :
       {get(nh, "map_frame", p.map_frame), get(nh, "base_frame", p.base_frame)})
    if (!error.empty()) return error;
  auto& n = p.navigation;
  // The safety check brakes with the controller's own deceleration limit.
  n.safety.max_deceleration = n.controller.limits.max_linear_acceleration;
  n.controller.nominal_period = 1.0 / std::max(n.control_rate, 1e-3);
  if (!(n.control_rate >= 1.0 && n.control_rate <= 1000.0))
    return "parameter control_rate must be in [1, 1000] Hz";
  // The core names nested fields with dots (recovery.wait_time); the parameters use slashes.
  if (std::string e = n.validate(); !e.empty()) {
    const std::size_t name_end = e.find(' ');
    std::replace(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(std::min(name_end, e.size())),
                 '.', '/');
    return "parameter " + e;
  }
  if (p.map_frame.empty()) return "parameter map_frame must not be empty";
  if (p.base_frame.empty()) return "parameter base_frame must not be empty";
  if (p.map_frame == p.base_frame) return "parameter map_frame must differ from base_frame";
  if (!(p.plan_timeout > 0.0) || !std::isfinite(p.plan_timeout))
    return "parameter plan_timeout must be > 0 s";
  if (!(p.max_plan_age >= 0.0) || !std::isfinite(p.max_plan_age))
    return "parameter max_plan_age must be >= 0 s";
  return {};
}

std::string describe(ControllerNodeParams& p) {
  return describeTable(table(p)) + "map_frame: " + p.map_frame + "\nbase_frame: " + p.base_frame;
}

}  // namespace sparse_nav::ros_params
