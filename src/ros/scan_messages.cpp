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

}  // namespace sparse_nav::ros_conversions
