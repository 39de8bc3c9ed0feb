#include "sparse_nav/ros/sim_conversions.hpp"

namespace sparse_nav::ros_conversions {

visualization_msgs::MarkerArray peopleMarkers(const std::vector<core::sim::Person>& people,
                                              double radius, const std::string& frame,
                                              const ros::Time& stamp) {
  visualization_msgs::MarkerArray markers;
  int id = 0;
  for (const core::sim::Person& p : people) {
    visualization_msgs::Marker m;
    m.header.stamp = stamp;
    m.header.frame_id = frame;
    m.ns = "people";
    m.id = id++;
    m.type = visualization_msgs::Marker::CYLINDER;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.position.x = p.position.x();
    m.pose.position.y = p.position.y();
    m.pose.position.z = 0.85;
    m.pose.orientation.w = 1.0;
    m.scale.x = m.scale.y = 2.0 * radius;
    m.scale.z = 1.7;
    m.color.r = 0.9f;
    m.color.g = 0.5f;
    m.color.b = 0.1f;
    m.color.a = 0.8f;
    m.lifetime = ros::Duration(1.0);
    markers.markers.push_back(m);
  }
  return markers;
}

}  // namespace sparse_nav::ros_conversions
