#include "sparse_nav/ros/tf_wait.hpp"

#include <ros/init.h>

#include <algorithm>
#include <cmath>

namespace sparse_nav::ros_tf {

geometry_msgs::TransformStamped lookupTransformWall(const tf2_ros::Buffer& buffer,
                                                    const std::string& target,
                                                    const std::string& source,
                                                    const ros::Time& time, double timeout_s) {
  const double timeout = std::isfinite(timeout_s) ? std::clamp(timeout_s, 0.0, 3600.0) : 0.0;
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (!buffer.canTransform(target, source, time) && !ros::isShuttingDown() &&
         ros::WallTime::now() < end)
    ros::WallDuration(0.002).sleep();
  return buffer.lookupTransform(target, source, time);  // throws with tf2's reason
}

}  // namespace sparse_nav::ros_tf
