#include "sparse_nav/ros/planner_conversions.hpp"

#include <cmath>

#include "sparse_nav/ros/conversions.hpp"

namespace sparse_nav::ros_conversions {

namespace {

geometry_msgs::Point point(const Eigen::Vector2d& p, double z = 0.0) {
  geometry_msgs::Point q;
  q.x = p.x();
  q.y = p.y();
  q.z = z;
  return q;
}

visualization_msgs::Marker lineMarker(const std::string& ns, int type, const std::string& frame,
                                      const ros::Time& stamp, double width, float r, float g,
                                      float b, float a) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame;
  m.header.stamp = stamp;
  m.ns = ns;
  m.id = 0;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = width;
  m.color.r = r;
  m.color.g = g;
  m.color.b = b;
  m.color.a = a;
  return m;
}

}  // namespace

bool fromOccupancyGridMsg(const nav_msgs::OccupancyGrid& msg, io::MapServerMap& map,
                          std::string* error) {
  const auto& info = msg.info;
  const std::size_t cells = static_cast<std::size_t>(info.width) * info.height;
  if (!(info.resolution > 0.0f) || !std::isfinite(info.resolution)) {
    if (error) *error = "occupancy grid resolution must be > 0";
    return false;
  }
  if (msg.data.size() != cells) {
    if (error)
      *error = "occupancy grid has " + std::to_string(msg.data.size()) + " cells, expected " +
               std::to_string(info.width) + " x " + std::to_string(info.height);
    return false;
  }
  map = io::MapServerMap();
  map.width = static_cast<int>(info.width);
  map.height = static_cast<int>(info.height);
  map.resolution = info.resolution;
  const core::Pose2 origin = fromPoseMsg(info.origin);
  map.origin_x = origin.x;
  map.origin_y = origin.y;
  map.origin_yaw = origin.yaw;
  map.occupancy.assign(msg.data.begin(), msg.data.end());
  return true;
}

void toPathMsg(const std::vector<Eigen::Vector2d>& points, std::optional<double> goal_yaw,
               const std::string& frame, const ros::Time& stamp, nav_msgs::Path& path) {
  path.header.frame_id = frame;
  path.header.stamp = stamp;
  path.poses.resize(points.size());
  double yaw = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i + 1 < points.size()) {
      const Eigen::Vector2d d = points[i + 1] - points[i];
      if (d.squaredNorm() > 0.0) yaw = std::atan2(d.y(), d.x());
    } else if (goal_yaw) {
      yaw = *goal_yaw;
    }
    auto& pose = path.poses[i];
    pose.header.frame_id = frame;
    pose.header.stamp = stamp;
    pose.pose = toPoseMsg(core::Pose2(points[i].x(), points[i].y(), yaw));
  }
}

void toGraphMarkers(const core::VoronoiPlanner& planner, const core::PlanResult* last_plan,
                    int max_pruned, const std::string& frame, const ros::Time& stamp,
                    visualization_msgs::MarkerArray& markers) {
  using visualization_msgs::Marker;
  markers.markers.clear();
  Marker clear;
  clear.header.frame_id = frame;
  clear.header.stamp = stamp;
  clear.action = Marker::DELETEALL;
  markers.markers.push_back(clear);

  Marker kept =
      lineMarker("kept_edges", Marker::LINE_LIST, frame, stamp, 0.03, 0.1f, 0.8f, 0.2f, 1.0f);
  Marker pruned =
      lineMarker("pruned_edges", Marker::LINE_LIST, frame, stamp, 0.01, 0.6f, 0.6f, 0.6f, 0.5f);
  int pruned_count = 0;
  for (const core::VoronoiEdge& e : planner.edges()) {
    if (e.state == core::EdgeState::kKept) {
      kept.points.push_back(point(e.a));
      kept.points.push_back(point(e.b));
    } else if (pruned_count < max_pruned) {
      ++pruned_count;
      pruned.points.push_back(point(e.a));
      pruned.points.push_back(point(e.b));
    }
  }
  if (!kept.points.empty()) markers.markers.push_back(kept);
  if (!pruned.points.empty()) markers.markers.push_back(pruned);

  const auto& hull = planner.hull();
  if (hull.size() >= 2) {
    Marker h = lineMarker("hull", Marker::LINE_STRIP, frame, stamp, 0.04, 0.2f, 0.3f, 1.0f, 1.0f);
    for (const auto& p : hull) h.points.push_back(point(p));
    h.points.push_back(point(hull.front()));
    markers.markers.push_back(h);
  }

  // The unshortcut path is start, edge split, graph vertices..., edge split, goal: its first and
  // last segments are the connectors.
  if (last_plan && last_plan->ok() && last_plan->path_unshortcut.size() >= 3) {
    const auto& p = last_plan->path_unshortcut;
    Marker c =
        lineMarker("connectors", Marker::LINE_LIST, frame, stamp, 0.04, 1.0f, 0.55f, 0.0f, 1.0f);
    c.points = {point(p[0]), point(p[1]), point(p[p.size() - 2]), point(p.back())};
    markers.markers.push_back(c);
  }
}

}  // namespace sparse_nav::ros_conversions
