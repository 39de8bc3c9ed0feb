#pragma once
// LaserScan message -> base-frame points, the work of the LaserBridge nodelet without its tf
// lookups (so it is testable without roscore, test/ros/conversions_test.cpp).
//
// Readings are classified by core::classifyBeam, as in core::scanToPoints: NaN / inf, below min
// (max of the scan's range_min and min_range), no return (>= the scan's range_max) and beyond
// max_range are dropped and counted; beams whose angle (laser frame) lies outside [angle_min,
// angle_max] are dropped and counted as out of window (e.g. to mask the robot's own body).
//
// De-skew (optional): beam i is measured at stamp + i * time_increment while the robot moves.
// Given the base's motion over the sweep (base at the last beam, in the base frame at the first
// beam, from the odometry tf at the two instants), each beam's point is moved by the fraction
// i / (n - 1) of that motion (x, y and yaw interpolated linearly: constant velocity over one
// sweep), so that all points are expressed in the base frame at the scan stamp.

#include <sensor_msgs/LaserScan.h>
#include <tf2/LinearMath/Transform.h>

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/common/laser_scan.hpp"
#include "sparse_nav/core/common/pose2.hpp"

namespace sparse_nav::ros_conversions {

struct ScanProjectionConfig {
  double min_range = 0.05;                                      ///< m
  double max_range = 40.0;                                      ///< m
  double angle_min = -std::numeric_limits<double>::infinity();  ///< rad, laser frame
  double angle_max = std::numeric_limits<double>::infinity();   ///< rad, laser frame
  /// "" or a message naming the bad field (min_range, max_range, angle_min, angle_max).
  std::string validate() const;
};

struct ProjectedScan {
  std::vector<Eigen::Vector3d> points;  ///< base frame at the scan stamp, in beam order
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();  ///< laser origin, base frame, at stamp
  core::ScanFilterStats stats;
  std::size_t out_of_window = 0;
};

/// The sweep's duration (s): (n - 1) * time_increment (may be negative for clockwise lasers).
double sweepDuration(const sensor_msgs::LaserScan& msg);

/// Projects a scan (checked with checkLaserScan first) with the mounting `base_from_laser`
/// (full 3D). `motion` is the base at the last beam in the base frame at the first beam (see the
/// file comment); nullopt: no de-skew.
ProjectedScan projectScan(const sensor_msgs::LaserScan& msg, const tf2::Transform& base_from_laser,
                          const ScanProjectionConfig& config,
                          const std::optional<core::Pose2>& motion = std::nullopt);

}  // namespace sparse_nav::ros_conversions
