#pragma once
// LaserScan messages to and from the points the SLAM sees, shared by every path that turns a
// scan into a base-frame cloud (the LaserBridge nodelet, sparse_nav_offline on a rosbag) and by
// the tools that write scans into bags (carmen_to_bag). One function per direction, so the
// offline and the nodelet pipelines cannot drift apart.

#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2/LinearMath/Transform.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sparse_nav/core/laser_scan.hpp"
#include "sparse_nav/core/scan_points.hpp"

namespace sparse_nav::ros_conversions {

/// A core scan as a LaserScan message in `frame_id` (laser_in_base is not part of it: it goes
/// out as tf). Beam i's angle is angle_min + i * angle_increment, exactly the core's convention,
/// with both numbers rounded to float32 (the message type): within 2e-7 rad of the core's beam
/// angles for a 360-beam scan. angle_max is the last beam's angle. Ranges are copied as they
/// are, including NaN, inf and readings >= range_max (no return): a LaserScan consumer, and
/// core::scanToPoints, drop them exactly as they would drop them from the core scan.
sensor_msgs::LaserScan toLaserScanMsg(const core::LaserScan& scan, const std::string& frame_id);

/// The LaserBridge's conversion: the valid readings of `msg` (core::scanToPoints with
/// `config`; the counts are added to `*stats` when given) moved into the base frame with the
/// full 3D `base_from_laser`, as a toViewpointCloud2 cloud (float32 x, y, z and the laser
/// origin as vp_x, vp_y, vp_z) in `base_frame` with the scan's stamp. No-return beams give no
/// point (the cloud carries returns only). The message must have passed checkLaserScan().
void scanToBaseCloud(const sensor_msgs::LaserScan& msg, const tf2::Transform& base_from_laser,
                     const core::ScanPointsConfig& config, const std::string& base_frame,
                     sensor_msgs::PointCloud2& cloud, core::ScanFilterStats* stats = nullptr);

}  // namespace sparse_nav::ros_conversions
