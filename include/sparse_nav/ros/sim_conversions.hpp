#pragma once
// The Simulator's walking people as rviz markers (the nodelet publishes them on ~people).

#include <ros/time.h>
#include <visualization_msgs/MarkerArray.h>

#include <string>
#include <vector>

#include "sparse_nav/core/sim/walking_people.hpp"

namespace sparse_nav::ros_conversions {

/// One cylinder per person (diameter 2 radius, 1.7 m tall, orange), living 1 s.
visualization_msgs::MarkerArray peopleMarkers(const std::vector<core::sim::Person>& people,
                                              double radius, const std::string& frame,
                                              const ros::Time& stamp);

}  // namespace sparse_nav::ros_conversions
