#pragma once
// Loads the core config structs from ROS parameters. Only this module knows parameter names;
// config/slam.yaml lists every one with its default, docs/ARCHITECTURE.md explains them.
// Errors are values: a message naming the parameter, never an exit() (a nodelet shares its
// process with others).

#include <ros/node_handle.h>

#include <string>
#include <vector>

#include "sparse_nav/core/slam/mapper.hpp"

namespace sparse_nav::ros_params {

/// Reads `name` into `value` when it is set; leaves the default otherwise. Returns an error
/// naming the parameter when it is set with the wrong type (ints are accepted for doubles).
std::string get(const ros::NodeHandle& nh, const std::string& name, double& value);
std::string get(const ros::NodeHandle& nh, const std::string& name, int& value);
std::string get(const ros::NodeHandle& nh, const std::string& name, bool& value);
std::string get(const ros::NodeHandle& nh, const std::string& name, std::string& value);
std::string get(const ros::NodeHandle& nh, const std::string& name, std::vector<double>& value);

/// One named parameter bound to a field (exactly one of d, i, b set). A table of them drives
/// both loading and describing a large config (the mapper's, the controller's), so the two
/// cannot drift apart; every value still goes through get().
struct ParamEntry {
  std::string name;
  double* d = nullptr;
  int* i = nullptr;
  bool* b = nullptr;
};
/// get() of each entry in order; "" or the first error.
std::string loadTable(const ros::NodeHandle& nh, const std::vector<ParamEntry>& table);
/// One "name: value" line per entry.
std::string describeTable(const std::vector<ParamEntry>& table);

/// Fills `config` (starting from its current values, normally the defaults) from the private
/// node handle `nh`:
///   eps_d, init (correlative|none), localization_only, min_points, icp_subsample,
///   search_subsample, normal_radius, odom_alpha1..4, window_sigmas, window_xy_base,
///   window_yaw_base, window_xy_max, window_yaw_max, window_xy_no_odometry,
///   window_yaw_no_odometry, adapt_odometry_noise, lost_after, relocalize,
///   relocalize_global_every, relocalize_confirm, relocalize_hypothesis_scans,
///   min_inlier_ratio, max_rms_residual, max_correction_xy,
///   max_correction_yaw, reject_back_faces, degenerate_prior, forget_seen_through,
///   forget_after, forget_margin, forget_max_range, forget_min_incidence, forget_view_spacing,
///   loop/{info_effective_points, info_sigma_min, info_floor_xy, info_floor_yaw} (the
///   registration information; "loop/" for the names' sake only: the Slam's loop closure is its
///   back end's, slam_params.hpp),
///   field/{resolution, radius, score_sigma, segment_half_length}, free_space/{resolution,
///   max_ray_length}, scan/{min_range, max_range}, icp/{metric (point_to_line|point_to_point),
///   rejection (cauchy|trimmed), max_iterations, max_correspondence_distance,
///   min_correspondence_distance, trim_ratio, cauchy_scale, convergence_translation,
///   convergence_rotation, prior_sigma_xy, prior_sigma_yaw, residual_sigma},
///   search/{coarse_yaw_step, fine_yaw_step, coarse_candidates, translation_penalty,
///   rotation_penalty}.
/// Then validates. Returns an empty string on success, else a message that starts with the
/// name of the offending parameter (or parameter group).
std::string loadMapperConfig(const ros::NodeHandle& nh, core::MapperConfig& config);

/// The effective configuration, one "name: value" per line, for logging once at start.
std::string describe(const core::MapperConfig& config);

}  // namespace sparse_nav::ros_params
