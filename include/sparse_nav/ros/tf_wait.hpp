#pragma once
// tf lookups that wait in wall time.
//
// tf2_ros::Buffer::lookupTransform(..., timeout) waits in ROS time. With use_sim_time and the
// Simulator in the same nodelet manager, a callback waiting there can hold the very worker thread
// that would run the Simulator's tick (nodelet pins each single-threaded queue to one worker), so
// the clock never advances and the wait never ends: the whole manager stops. (Found with the
// Planner's live-obstacle callback in sim.launch.) These wait in wall time instead.

#include <geometry_msgs/TransformStamped.h>
#include <ros/time.h>
#include <tf2_ros/buffer.h>

#include <string>

namespace sparse_nav::ros_tf {

/// buffer.lookupTransform(target, source, time) as soon as the buffer can give it, polling for at
/// most `timeout_s` wall seconds; throws tf2::TransformException (the buffer's own reason) when it
/// still cannot. time = ros::Time(0): the latest common time, as with tf2.
geometry_msgs::TransformStamped lookupTransformWall(const tf2_ros::Buffer& buffer,
                                                    const std::string& target,
                                                    const std::string& source,
                                                    const ros::Time& time, double timeout_s);

}  // namespace sparse_nav::ros_tf
