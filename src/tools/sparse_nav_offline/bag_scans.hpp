#pragma once
// Scans of a rosbag as the nodelet pipeline sees them, read with the rosbag_storage API (no
// roscore): each sensor_msgs/LaserScan is checked and converted exactly as the LaserBridge
// nodelet does with its default parameters (ros_conversions::checkLaserScan, projectScan with
// the full 3D tf base_frame <- laser frame at the scan stamp, no de-skew, toViewpointCloud2:
// float32), and read back as the Slam nodelet reads the cloud (fromPointCloud2, viewpointOf). The
// odometry prior is tf odom_frame -> base_frame at the scan stamp (a tf2::BufferCore holding every
// /tf and /tf_static message of the bag, so the interpolation is tf's own), or a nav_msgs/Odometry
// topic interpolated the same way.
//
// Differences from the nodelet pipeline, each reported by notes():
//  - a bag with no tf at all for the scan's frame: the laser is taken to be at the base origin
//    (the bridge would drop every scan; the scan_tools demo bags have no tf);
//  - a leading '/' on a frame id is dropped (tf2 rejects such ids).

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/common/laser_scan.hpp"
#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/common/scan_points.hpp"
#include "sparse_nav/ros/scan_projection.hpp"

namespace sparse_nav::offline {

/// True when the file starts with the rosbag v2.0 magic "#ROSBAG V2.0".
bool looksLikeRosbag(const std::string& path);

struct BagScanOptions {
  std::string scan_topic = "scan";  ///< matched with or without a leading '/'
  std::string base_frame = "base_link";
  std::string odom_frame = "odom";
  std::string odom_topic;  ///< empty: odometry from tf odom_frame -> base_frame
  bool use_odometry = true;
  ros_conversions::ScanProjectionConfig projection;  ///< the bridge's reading filter
};

struct BagScan {
  enum class Status {
    kOk,          ///< points (and odometry, when the bag has odometry) are ready
    kBadScan,     ///< inconsistent message: the bridge drops it
    kNoLaserTf,   ///< no tf base_frame <- laser frame at the stamp: the bridge skips it
    kNoOdometry,  ///< the bag has odometry, but not at this stamp: the Slam nodelet skips it
  };
  Status status = Status::kOk;
  std::string problem;  ///< why, for kBadScan / kNoLaserTf / kNoOdometry
  double stamp = 0.0;   ///< header stamp, seconds
  std::size_t beams = 0;
  std::vector<Eigen::Vector2d> points;  ///< base frame, as the Slam nodelet reads them
  /// The cloud's viewpoint (the laser origin in the base frame) as the Slam nodelet reads it.
  Eigen::Vector2d sensor_origin = Eigen::Vector2d::Zero();
  std::optional<core::Pose2> odometry;  ///< odom_frame <- base_frame at the stamp
};

class BagScanSource {
 public:
  /// Opens the bag and reads its tf / odometry. Throws core::InputError (unreadable bag, no
  /// such topic (the message lists the bag's topics), wrong message type).
  BagScanSource(const std::string& path, const BagScanOptions& options);
  ~BagScanSource();
  BagScanSource(const BagScanSource&) = delete;
  BagScanSource& operator=(const BagScanSource&) = delete;

  /// The next scan in bag order; false at the end.
  bool next(BagScan& out);
  std::size_t scanCount() const;
  /// "tf odom -> base_link", "topic /odom" or "none (...)".
  const std::string& odometrySource() const;
  bool hasOdometry() const;
  /// One line each: what differs from the nodelet pipeline (see the file comment).
  const std::vector<std::string>& notes() const;
  const core::ScanFilterStats& filtered() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sparse_nav::offline
