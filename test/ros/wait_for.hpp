#pragma once
// Waiting on a condition with a deadline (wall time), for the rostests of the planner,
// controller and whole stack: never a bare sleep and hope.

#include <ros/ros.h>

#include <functional>

namespace sparse_nav::test {

/// Polls `condition` every `period` s until it holds or `seconds` of wall time passed; returns
/// its last value.
inline bool waitFor(const std::function<bool()>& condition, double seconds, double period = 0.01) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    if (condition()) return true;
    ros::WallDuration(period).sleep();
  }
  return condition();
}

}  // namespace sparse_nav::test
