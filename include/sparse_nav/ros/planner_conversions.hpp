#pragma once
// Message conversions of the planner: occupancy grid -> planner map, planned path -> nav_msgs/Path,
// planner graph -> rviz markers. Free functions, tested in test/ros/planner_conversions_test.cpp.

#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <ros/time.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/planner/voronoi_planner.hpp"
#include "sparse_nav/io/map_server_map.hpp"

namespace sparse_nav::ros_conversions {

/// The grid as the map_server struct the planner-map builder takes (origin yaw from the
/// origin's quaternion). Returns false with `error` set for an inconsistent message (data size,
/// resolution).
bool fromOccupancyGridMsg(const nav_msgs::OccupancyGrid& msg, io::MapServerMap& map,
                          std::string* error = nullptr);

/// The planned points as a Path in `frame`: every pose faces the next point; the last pose takes
/// `goal_yaw` when given, else the direction of the last segment.
void toPathMsg(const std::vector<Eigen::Vector2d>& points, std::optional<double> goal_yaw,
               const std::string& frame, const ros::Time& stamp, nav_msgs::Path& path);

/// rviz markers of the planner's state, namespaces "kept_edges" (green), "pruned_edges" (grey;
/// at most `max_pruned` of them), "hull" (blue loop) and "connectors" (orange: the segments that
/// join the last plan's start and goal to the graph; none without a plan). Every call starts
/// with a DELETEALL marker so stale markers vanish.
void toGraphMarkers(const core::VoronoiPlanner& planner, const core::PlanResult* last_plan,
                    int max_pruned, const std::string& frame, const ros::Time& stamp,
                    visualization_msgs::MarkerArray& markers);

}  // namespace sparse_nav::ros_conversions
