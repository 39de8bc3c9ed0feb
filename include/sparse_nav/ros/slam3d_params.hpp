#pragma once
// The parameters of the sparse_nav/Slam3d nodelet (frames, odometry, publishing, the obstacle
// slice, the map file) plus the core Mapper3dConfig, loaded and validated in one place so that a
// bad value refuses to start the nodelet with the parameter's name. config/slam3d.yaml lists
// every parameter with its default; the README's Slam3d table explains them.

#include <ros/node_handle.h>

#include <string>

#include "sparse_nav/core/slam3d/mapper3d.hpp"
#include "sparse_nav/core/slam3d/obstacle_slice.hpp"

namespace sparse_nav::ros_params {

struct Slam3dParams {
  std::string map_frame = "map";
  std::string odom_frame = "odom";  ///< "" (or use_odometry false): constant velocity
  std::string base_frame = "base_link";
  /// true: the motion prior is tf odom_frame <- base_frame between two clouds' stamps (waited
  /// for up to tf_timeout), and map -> odom is published. false: constant velocity (a hand-held
  /// or odometry-less sensor, the BALM bag), and map -> base_frame is published.
  bool use_odometry = true;
  /// s (wall) to wait for a cloud's tf (sensor mounting, odometry) before it is skipped.
  double tf_timeout = 0.2;
  /// Clouds waiting while one is registered; beyond, the oldest is dropped (roscpp). A bag
  /// played in real time on a loaded machine needs a few; a live lidar, few for low latency.
  int queue_size = 5;
  double map_publish_period = 1.0;   ///< s, wall: map_points / obstacle_points at most this often
  double transform_tolerance = 0.1;  ///< s the map tf is future-dated by
  int trajectory_max_poses = 2000;   ///< at most this many poses in `trajectory` (decimated)
  std::string map_file;              ///< default path prefix of ~save_map ("" = ~/.ros/map3d)
  core::ObstacleSliceConfig slice;   ///< min_height, max_height, slice_eps (default eps_d)
  core::Mapper3dConfig mapper;

  /// True when the odometry tf is the prior.
  bool odometry() const { return use_odometry && !odom_frame.empty(); }
};

/// Fills `params` from the private node handle and validates them. Returns "" or a message
/// starting with "parameter NAME".
std::string loadSlam3dParams(const ros::NodeHandle& pnh, Slam3dParams& params);

/// The effective parameters, one line, for logging at start.
std::string describe(const Slam3dParams& params);

}  // namespace sparse_nav::ros_params
