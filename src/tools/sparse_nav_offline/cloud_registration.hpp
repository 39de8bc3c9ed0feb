#pragma once
// The core entry point the Slam nodelet uses for one base-frame cloud, for the offline tool's
// rosbag path: with the same entry point and the same conversions (bag_scans.hpp) the offline
// and the nodelet pipelines give the same trajectory on the same bag.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "sparse_nav/core/slam/mapper.hpp"

namespace sparse_nav::offline {

/// Registers base-frame `points` seen from `sensor_origin` (the cloud's viewpoint, the base
/// origin when it has none; stamp in seconds) as the Slam nodelet does with one laser:
/// Mapper::processPoints with one SensorPoints.
core::ScanUpdate registerCloud(core::Mapper& mapper, const std::vector<Eigen::Vector2d>& points,
                               const Eigen::Vector2d& sensor_origin, double stamp,
                               const std::optional<core::Pose2>& odometry);

}  // namespace sparse_nav::offline
