#pragma once
// Core scans as LaserScan messages, for the tools that write scans into bags (carmen_to_bag).
// The other direction (LaserScan -> base-frame points) is ros/scan_projection.hpp, shared by the
// LaserBridge nodelet and sparse_nav_offline's rosbag input.

#include <sensor_msgs/LaserScan.h>
#include <string>

#include "sparse_nav/core/common/laser_scan.hpp"

namespace sparse_nav::ros_conversions {

/// A core scan as a LaserScan message in `frame_id` (laser_in_base is not part of it: it goes
/// out as tf). Beam i's angle is angle_min + i * angle_increment, exactly the core's convention,
/// with both numbers rounded to float32 (the message type): within 2e-7 rad of the core's beam
/// angles for a 682-beam scan. angle_max is the last beam's angle. Ranges are copied as they
/// are, including NaN, inf and readings >= range_max (no return): a LaserScan consumer
/// (projectScan, the LaserBridge) drops them as core::scanToPoints drops them from the core scan.
sensor_msgs::LaserScan toLaserScanMsg(const core::LaserScan& scan, const std::string& frame_id);

}  // namespace sparse_nav::ros_conversions
