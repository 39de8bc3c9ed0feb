#pragma once
// What the whole-stack rostests (sim_navigation, sim_kidnap, fault_injection) watch of the
// running stack: the Simulator's ground truth, the Slam's pose, the Controller's status and the
// Simulator's collision count, and whether the Planner has built a graph. One subscriber set for
// all three, read under one lock; the tests keep only what is their own (their faults, boxes,
// services).

#include <actionlib_msgs/GoalStatus.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_msgs/UInt32.h>
#include <visualization_msgs/MarkerArray.h>
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/time_math.hpp"
#include "wait_for.hpp"

namespace sparse_nav::test {

// config/places.yaml
inline const core::Pose2 kFridge(6.25, 3.6, 1.57);
inline const core::Pose2 kLivingRoom(3.5, 3.0, 1.57);

class StackWatch {
 public:
  /// Subscribes to ground_truth, pose, controller/status and collisions (relative names).
  void start(ros::NodeHandle& nh) {
    subs_.push_back(nh.subscribe("ground_truth", 100, &StackWatch::onTruth, this));
    subs_.push_back(nh.subscribe("pose", 100, &StackWatch::onPose, this));
    subs_.push_back(nh.subscribe("controller/status", 10, &StackWatch::onStatus, this));
    subs_.push_back(nh.subscribe("collisions", 10, &StackWatch::onCollisions, this));
    subs_.push_back(nh.subscribe("planner/graph", 1, &StackWatch::onGraph, this));
  }
  /// The Planner has published a graph (latched, after each build): plans can be made. A fixed
  /// wait for it failed on a loaded machine (a build slower than the wait: "no map yet").
  bool havePlannerGraph() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return graphs_ > 0;
  }
  void shutdown() { subs_.clear(); }

  bool haveTruth() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return !truth_.empty();
  }
  /// The newest ground truth.
  core::Pose2 truth() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return truth_.empty() ? core::Pose2() : truth_.rbegin()->second;
  }
  /// Slam poses received so far.
  std::size_t poses() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return poses_;
  }
  ros::Time lastPoseStamp() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return pose_stamp_;
  }
  std::uint32_t collisions() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return collisions_;
  }
  /// Controller statuses received so far, and the newest.
  int statuses() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return statuses_;
  }
  actionlib_msgs::GoalStatus status() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
  }

  /// The newest Slam pose against the ground truth nearest its stamp: position and yaw error;
  /// false before both exist or when no truth lies within 0.05 s of the pose's stamp.
  bool poseError(double& dpos, double& dyaw) const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (truth_.empty() || poses_ == 0) return false;
    auto it = truth_.lower_bound(pose_stamp_);
    if (it == truth_.end()) it = std::prev(it);
    if (it != truth_.begin()) {
      const auto before = std::prev(it);
      if (std::abs(ros_time::secondsBetween(before->first, pose_stamp_)) <
          std::abs(ros_time::secondsBetween(pose_stamp_, it->first)))
        it = before;
    }
    if (std::abs(ros_time::secondsBetween(it->first, pose_stamp_)) > 0.05) return false;
    dpos = std::hypot(pose_.x - it->second.x, pose_.y - it->second.y);
    dyaw = std::abs(core::normalizeAngle(pose_.yaw - it->second.yaw));
    return true;
  }
  /// The Slam's newest pose is within `xy` m and `yaw` rad of the newest ground truth: what
  /// the robot believes now is right. (Not at the pose's stamp: after a kidnap the last pose
  /// before it would match the truth before it, and a lost Slam publishes no new one.)
  bool tracking(double xy, double yaw = 0.1) const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (truth_.empty() || poses_ == 0) return false;
    const core::Pose2& t = truth_.rbegin()->second;
    return std::hypot(pose_.x - t.x, pose_.y - t.y) < xy &&
           std::abs(core::normalizeAngle(pose_.yaw - t.yaw)) < yaw;
  }

  /// From now on, the closest the robot (ground truth) comes to `point`.
  void watchClearance(const Eigen::Vector2d& point) {
    std::lock_guard<std::mutex> lock(mutex_);
    clearance_point_ = point;
    closest_ = std::numeric_limits<double>::infinity();
  }
  double closestApproach() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return closest_;
  }

  /// Waits until a status newer than the `before`-th says the goal is no longer active; the
  /// final status, or nullopt after `seconds` of wall time.
  std::optional<actionlib_msgs::GoalStatus> waitForGoalEnd(int before, double seconds) const {
    const bool ended = waitFor(
        [&] {
          std::lock_guard<std::mutex> lock(mutex_);
          return statuses_ > before && status_.status != actionlib_msgs::GoalStatus::ACTIVE;
        },
        seconds);
    if (!ended) return std::nullopt;
    return status();
  }

 private:
  void onTruth(const nav_msgs::Odometry::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    const core::Pose2 p = ros_conversions::fromPoseMsg(m->pose.pose);
    truth_[m->header.stamp] = p;
    while (truth_.size() > kTruthKept) truth_.erase(truth_.begin());
    if (clearance_point_)
      closest_ =
          std::min(closest_, std::hypot(p.x - clearance_point_->x(), p.y - clearance_point_->y()));
  }
  void onPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    pose_ = ros_conversions::fromPoseMsg(m->pose.pose);
    pose_stamp_ = m->header.stamp;
    ++poses_;
  }
  void onStatus(const actionlib_msgs::GoalStatus::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    status_ = *m;
    ++statuses_;
  }
  void onCollisions(const std_msgs::UInt32::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    collisions_ = m->data;
  }
  void onGraph(const visualization_msgs::MarkerArray::ConstPtr&) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++graphs_;
  }

  static constexpr std::size_t kTruthKept = 5000;  // 100 s of the Simulator's 50 Hz
  std::vector<ros::Subscriber> subs_;
  mutable std::mutex mutex_;
  std::map<ros::Time, core::Pose2> truth_;
  core::Pose2 pose_;
  ros::Time pose_stamp_;
  std::size_t poses_ = 0;
  actionlib_msgs::GoalStatus status_;
  int statuses_ = 0;
  std::size_t graphs_ = 0;
  std::uint32_t collisions_ = 0;
  std::optional<Eigen::Vector2d> clearance_point_;
  double closest_ = std::numeric_limits<double>::infinity();
};

}  // namespace sparse_nav::test
