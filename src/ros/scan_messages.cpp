#include "sparse_nav/ros/scan_messages.hpp"

#include "sparse_nav/ros/conversions.hpp"

namespace sparse_nav::ros_conversions {

sensor_msgs::LaserScan toLaserScanMsg(const core::LaserScan& scan, const std::string& frame_id) {
  sensor_msgs::LaserScan msg;
  msg.header.stamp = toRosTime(scan.stamp);
  msg.header.frame_id = frame_id;
  msg.angle_min = static_cast<float>(scan.angle_min);
  msg.angle_increment = static_cast<float>(scan.angle_increment);
  // The last beam's angle, computed as a consumer computes it (from the float32 values).
  const std::size_t n = scan.ranges.size();
  msg.angle_max = static_cast<float>(static_cast<double>(msg.angle_min) +
                                     static_cast<double>(n > 0 ? n - 1 : 0) *
                                         static_cast<double>(msg.angle_increment));
  msg.time_increment = 0.0f;  // unknown: the logs give one stamp per sweep
  msg.scan_time = 0.0f;
  msg.range_min = static_cast<float>(scan.range_min);
  msg.range_max = static_cast<float>(scan.range_max);
  msg.ranges = scan.ranges;
  return msg;
}

void scanToBaseCloud(const sensor_msgs::LaserScan& msg, const tf2::Transform& base_from_laser,
                     const core::ScanPointsConfig& config, const std::string& base_frame,
                     sensor_msgs::PointCloud2& cloud, core::ScanFilterStats* stats) {
  // Points in the laser frame first (identity mounting), then the full 3D transform, so that an
  // upside-down or tilted laser is handled.
  const core::ScanPoints sp = core::scanToPoints(fromMsg(msg), config);
  if (stats) stats->add(sp.stats);
  cloud.header.stamp = msg.header.stamp;
  cloud.header.frame_id = base_frame;
  std::vector<Eigen::Vector3d> points;
  points.reserve(sp.points.size());
  for (const Eigen::Vector2d& p : sp.points) {
    const tf2::Vector3 b = base_from_laser * tf2::Vector3(p.x(), p.y(), 0.0);
    points.emplace_back(b.x(), b.y(), b.z());
  }
  const tf2::Vector3& o = base_from_laser.getOrigin();
  toViewpointCloud2(points, Eigen::Vector3d(o.x(), o.y(), o.z()), cloud);
}

}  // namespace sparse_nav::ros_conversions
