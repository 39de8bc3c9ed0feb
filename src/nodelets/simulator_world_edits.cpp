// The Simulator's world edits: obstacles placed and removed, teleports, doors on their schedules,
// and the test-only injected faults (~fault/*). See simulator.cpp for the interface.

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "simulator_nodelet.hpp"

namespace sparse_nav {

namespace conv = ros_conversions;

void SimulatorNodelet::obstacleCallback(const geometry_msgs::PointStamped::ConstPtr& msg) {
  const double x = msg->point.x, y = msg->point.y;
  if (!msg->header.frame_id.empty() && msg->header.frame_id != params_.ground_truth_frame) {
    NODELET_WARN("Simulator: obstacle refused: frame '%s', expected '%s'",
                 msg->header.frame_id.c_str(), params_.ground_truth_frame.c_str());
    return;
  }
  const core::sim::OccupancyWorld& now = base_->world();
  if (!std::isfinite(x) || !std::isfinite(y) || now.occupiedAt(x, y)) {
    NODELET_WARN("Simulator: obstacle at (%.2f, %.2f) refused: not in the world's free space", x,
                 y);
    return;
  }
  std::vector<Eigen::Vector2d> obstacles = obstacles_;
  obstacles.emplace_back(x, y);
  if (!rebuildWorld(obstacles, door_closed_)) {
    NODELET_WARN("Simulator: obstacle at (%.2f, %.2f) refused: it would overlap the robot", x, y);
    return;
  }
  obstacles_ = std::move(obstacles);
  NODELET_INFO("Simulator: obstacle of radius %.2f m placed at (%.2f, %.2f)",
               params_.obstacle_radius, x, y);
}

void SimulatorNodelet::teleportCallback(const geometry_msgs::PoseStamped::ConstPtr& msg) {
  if (!msg->header.frame_id.empty() && msg->header.frame_id != params_.ground_truth_frame) {
    NODELET_WARN("Simulator: ~teleport refused: frame '%s', expected '%s'",
                 msg->header.frame_id.c_str(), params_.ground_truth_frame.c_str());
    return;
  }
  const core::Pose2 to = conv::fromPoseMsg(msg->pose);
  const core::Pose2 from = base_->pose();
  if (!base_->teleport(to)) {
    NODELET_WARN(
        "Simulator: ~teleport to (%.2f, %.2f, %.2f) refused: not finite, or the robot "
        "would overlap an obstacle",
        to.x, to.y, to.yaw);
    return;
  }
  // The odometry does not see the carry: it goes on from here as if nothing had happened.
  true_at_last_odom_ = to;
  NODELET_INFO("Simulator: robot teleported from (%.2f, %.2f, %.2f) to (%.2f, %.2f, %.2f)", from.x,
               from.y, from.yaw, to.x, to.y, to.yaw);
}

void SimulatorNodelet::removeObstacleCallback(const geometry_msgs::PointStamped::ConstPtr& msg) {
  const Eigen::Vector2d at(msg->point.x, msg->point.y);
  if (!msg->header.frame_id.empty() && msg->header.frame_id != params_.ground_truth_frame) {
    NODELET_WARN("Simulator: ~remove_obstacle ignored: frame '%s', expected '%s'",
                 msg->header.frame_id.c_str(), params_.ground_truth_frame.c_str());
    return;
  }
  auto nearest = obstacles_.end();
  double best = 0.5;  // m
  for (auto it = obstacles_.begin(); it != obstacles_.end(); ++it)
    if (const double d = (*it - at).norm(); d <= best) {
      best = d;
      nearest = it;
    }
  if (nearest == obstacles_.end()) {
    NODELET_WARN("Simulator: ~remove_obstacle: no obstacle within 0.5 m of (%.2f, %.2f)", at.x(),
                 at.y());
    return;
  }
  const Eigen::Vector2d removed = *nearest;
  std::vector<Eigen::Vector2d> obstacles = obstacles_;
  obstacles.erase(obstacles.begin() + (nearest - obstacles_.begin()));
  // The world again from the loaded one (the discs are rasterised, so one cannot be taken out
  // of the grid by itself where two overlap).
  if (!rebuildWorld(obstacles, door_closed_)) {  // the robot stands in another obstacle
    NODELET_WARN("Simulator: ~remove_obstacle: the robot overlaps another obstacle; not removed");
    return;
  }
  obstacles_ = std::move(obstacles);
  NODELET_INFO("Simulator: obstacle at (%.2f, %.2f) removed", removed.x(), removed.y());
}

void SimulatorNodelet::odomGapCallback(const std_msgs::Float64::ConstPtr& msg) {
  const double t = params_.start_time + static_cast<double>(step_index_) * params_.step;
  if (!(std::isfinite(msg->data) && msg->data >= 0.0)) return;
  odom_gap_until_ = t + msg->data;
  NODELET_WARN("Simulator: fault: no odometry (odom, tf %s -> %s) for %.2f s",
               params_.odom_frame.c_str(), params_.base_frame.c_str(), msg->data);
}

void SimulatorNodelet::odomJumpCallback(const geometry_msgs::Point::ConstPtr& msg) {
  if (!std::isfinite(msg->x) || !std::isfinite(msg->y)) return;
  odom_pose_ = core::Pose2(odom_pose_.x + msg->x, odom_pose_.y + msg->y, odom_pose_.yaw);
  NODELET_WARN("Simulator: fault: odometry jumped by (%.2f, %.2f) m", msg->x, msg->y);
}

void SimulatorNodelet::scanBurstCallback(const std_msgs::Float64MultiArray::ConstPtr& msg) {
  if (msg->data.size() != 2 || !(msg->data[0] >= 1.0) || !(msg->data[1] >= 0.0) ||
      !std::isfinite(msg->data[0]) || !std::isfinite(msg->data[1]))
    return;
  const double t = params_.start_time + static_cast<double>(step_index_) * params_.step;
  burst_every_ = std::max(1, static_cast<int>(std::lround(scan_every_ / msg->data[0])));
  burst_until_ = t + msg->data[1];
  NODELET_WARN("Simulator: fault: scans every %d steps (%.1f Hz) for %.2f s", burst_every_,
               1.0 / (burst_every_ * params_.step), msg->data[1]);
}

bool SimulatorNodelet::rebuildWorld(const std::vector<Eigen::Vector2d>& obstacles,
                                    const std::vector<bool>& door_closed) {
  auto rebuilt = std::make_shared<core::sim::OccupancyWorld>(*static_world_);
  for (const auto& o : obstacles) rebuilt->addDisc(o.x(), o.y(), params_.obstacle_radius);
  for (std::size_t i = 0; i < params_.doors.size(); ++i)
    if (door_closed[i])
      rebuilt->addSegment(params_.doors[i].a.x(), params_.doors[i].a.y(), params_.doors[i].b.x(),
                          params_.doors[i].b.y());
  if (!base_->replaceWorld(rebuilt)) return false;
  if (people_) people_->setWorld(rebuilt);
  return true;
}

void SimulatorNodelet::updateDoors(double t) {
  std::vector<bool> wanted(params_.doors.size());
  bool change = false;
  for (std::size_t i = 0; i < params_.doors.size(); ++i) {
    wanted[i] = !params_.doors[i].openAt(t);
    if (wanted[i] && !door_closed_[i] && people_) {
      // A door does not close on a person standing in it (they would be inside the wall).
      const core::sim::Door& d = params_.doors[i];
      for (const core::sim::Person& p : people_->people()) {
        const Eigen::Vector2d ab = d.b - d.a;
        const double u = std::clamp((p.position - d.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        if ((d.a + u * ab - p.position).norm() < params_.people.radius + 0.05) wanted[i] = false;
      }
    }
    change = change || wanted[i] != door_closed_[i];
  }
  if (!change) return;
  if (!rebuildWorld(obstacles_, wanted)) {
    ++door_waits_;  // the robot stands in a doorway: the door waits
    NODELET_INFO_THROTTLE(10.0, "Simulator: a door waits: the robot is in it (%zu steps)",
                          door_waits_);
    return;
  }
  for (std::size_t i = 0; i < params_.doors.size(); ++i)
    if (wanted[i] != door_closed_[i])
      NODELET_INFO("Simulator: door %zu (%.2f, %.2f)-(%.2f, %.2f) %s at t = %.1f s", i + 1,
                   params_.doors[i].a.x(), params_.doors[i].a.y(), params_.doors[i].b.x(),
                   params_.doors[i].b.y(), wanted[i] ? "closed" : "opened", t);
  door_closed_ = std::move(wanted);
}

}  // namespace sparse_nav
