#pragma once
// 3D point clouds and 6-DoF poses between ROS messages and the core (core/slam3d/mapper3d.hpp),
// shared by the Slam3d nodelet, the offline tool's PointCloud2 bag reader and pcd_to_bag, so that a
// PCD folder, its bag and the nodelet see the same numbers: clouds are float32 x, y, z in both
// directions (as PCD files and 3D lidar drivers give them), read into double without rounding.

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>
#include <sensor_msgs/PointCloud2.h>
#include <Eigen/Geometry>

#include <cstddef>
#include <string>
#include <vector>

namespace sparse_nav::ros_conversions {

/// The x, y, z of every finite point of a cloud with x, y and z fields of type float32 or
/// float64 (any layout, any other fields, organised or not). Non-finite points (an organised
/// cloud's no-returns) are left out and counted in `non_finite`. Returns false, with `error`
/// set, for a cloud without such fields, a big-endian one or inconsistent sizes.
bool fromPointCloud2Xyz(const sensor_msgs::PointCloud2& cloud, std::vector<Eigen::Vector3d>& points,
                        std::size_t* non_finite = nullptr, std::string* error = nullptr);

/// Points as a dense unorganised PointCloud2 with float32 fields x, y, z (the header is the
/// caller's).
void toPointCloud2Xyz(const std::vector<Eigen::Vector3f>& points, sensor_msgs::PointCloud2& cloud);
void toPointCloud2Xyz(const std::vector<Eigen::Vector3d>& points, sensor_msgs::PointCloud2& cloud);

Eigen::Isometry3d fromTransformMsg3(const geometry_msgs::Transform& t);
geometry_msgs::Transform toTransformMsg3(const Eigen::Isometry3d& pose);
geometry_msgs::Pose toPoseMsg3(const Eigen::Isometry3d& pose);

}  // namespace sparse_nav::ros_conversions
