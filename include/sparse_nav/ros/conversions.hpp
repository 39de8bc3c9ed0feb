#pragma once
// Conversions between ROS messages and the ROS-free core types (cartographer_ros'
// msg_conversion): free functions only, each with a round-trip test in
// test/ros/conversions_test.cpp. This header and params.hpp are the only ROS-aware headers.

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/time.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2/LinearMath/Transform.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "sparse_nav/core/common/laser_scan.hpp"
#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/slam/occupancy_render.hpp"

namespace sparse_nav::ros_conversions {

/// ros::Time <-> seconds as a double (the core's time unit). toRosTime never throws: a negative,
/// NaN or too large (>= 2^32 - 1 s) value gives ros::Time(0), "no time". Arithmetic on stamps:
/// ros/time_math.hpp.
double toSeconds(const ros::Time& t);
ros::Time toRosTime(double seconds);

/// A LaserScan message as a core scan (laser_in_base = identity: the caller sets the mounting).
/// The message is taken as it is; check it first with checkLaserScan().
core::LaserScan fromMsg(const sensor_msgs::LaserScan& msg);

/// Empty when the scan's fields are consistent, else what is wrong: non-finite or zero angle
/// increment, angle_max not matching angle_min + (n - 1) * angle_increment, bad range limits.
/// An empty `ranges` is consistent (it simply gives no points).
std::string checkLaserScan(const sensor_msgs::LaserScan& msg);

/// Planar poses as 3D transforms (z = 0, rotation about +z only). The 3D -> 2D direction drops
/// z, roll and pitch; yaw is taken from the rotation's x axis projected on the plane.
geometry_msgs::Transform toTransformMsg(const core::Pose2& p);
core::Pose2 fromTransformMsg(const geometry_msgs::Transform& t);
tf2::Transform toTf2(const core::Pose2& p);
core::Pose2 fromTf2(const tf2::Transform& t);
geometry_msgs::Pose toPoseMsg(const core::Pose2& p);
core::Pose2 fromPoseMsg(const geometry_msgs::Pose& p);

/// Planar points as a PointCloud2 with float32 fields x, y, z (z = 0), dense, unorganised
/// (height 1). The header (frame, stamp) is the caller's.
void toPointCloud2(const std::vector<Eigen::Vector2d>& points, sensor_msgs::PointCloud2& cloud);
/// The x, y of every finite point of a cloud with float32 x and y fields (any layout, any other
/// fields). Returns false, with `error` set, when the cloud has no float32 x/y fields or its
/// sizes are inconsistent.
bool fromPointCloud2(const sensor_msgs::PointCloud2& cloud, std::vector<Eigen::Vector2d>& points,
                     std::string* error = nullptr);

/// The cloud LaserBridge publishes: base-frame points with float32 fields x, y, z and the
/// laser's origin in the base frame at the scan stamp as float32 fields vp_x, vp_y, vp_z (the
/// names of PCL's PointWithViewpoint), the same for every point of one cloud. It is how several
/// lasers share one `points` topic: each cloud says where its rays started (free-space
/// ray-casting, normal orientation), and no laser frame has to be looked up downstream.
void toViewpointCloud2(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& viewpoint,
                       sensor_msgs::PointCloud2& cloud);
/// The viewpoint (vp_x, vp_y) of a cloud's first point. False when the cloud has no float32
/// vp_x/vp_y fields, no points, or a non-finite viewpoint (the caller then assumes the base
/// origin). Call after fromPointCloud2 accepted the cloud's layout.
bool viewpointOf(const sensor_msgs::PointCloud2& cloud, Eigen::Vector2d& viewpoint);

/// A rendered occupancy grid as a message (info.map_load_time, header are the caller's).
void toOccupancyGridMsg(const core::OccupancyGridData& grid, nav_msgs::OccupancyGrid& msg);

}  // namespace sparse_nav::ros_conversions
