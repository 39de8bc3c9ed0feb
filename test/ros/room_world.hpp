#pragma once
// Shared by the Slam rostests: an 8 x 6 m room with a pillar, an exact ray cast, LaserScan
// messages simulated from a laser pose, a waiter on conditions with deadlines, and a /rosout
// watcher (nodelets report refusals only in their log).

#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/LaserScan.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/ros/conversions.hpp"

namespace sparse_nav::room {

constexpr double kXMin = -3.0, kXMax = 5.0, kYMin = -2.0, kYMax = 4.0;
constexpr double kPillarX0 = 1.5, kPillarX1 = 2.0, kPillarY0 = 2.0, kPillarY1 = 2.5;

/// Distance from (x, y) along `angle` to the walls or the pillar (axis-aligned boxes).
inline double rayCast(double x, double y, double angle) {
  const double dx = std::cos(angle), dy = std::sin(angle);
  double t = std::numeric_limits<double>::infinity();
  if (dx > 1e-12) t = std::min(t, (kXMax - x) / dx);
  if (dx < -1e-12) t = std::min(t, (kXMin - x) / dx);
  if (dy > 1e-12) t = std::min(t, (kYMax - y) / dy);
  if (dy < -1e-12) t = std::min(t, (kYMin - y) / dy);
  // Slab test for the pillar.
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  const double lo[2] = {kPillarX0, kPillarY0}, hi[2] = {kPillarX1, kPillarY1};
  const double o[2] = {x, y}, d[2] = {dx, dy};
  bool hit = true;
  for (int k = 0; k < 2 && hit; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      hit = o[k] >= lo[k] && o[k] <= hi[k];
      continue;
    }
    double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    hit = t0 <= t1;
  }
  if (hit && t0 > 1e-9) t = std::min(t, t0);
  return t;
}

/// A scan of `beams` beams over [angle_min, angle_min + (beams-1) * inc] from `laser` (world).
inline sensor_msgs::LaserScan::Ptr simulateScan(const core::Pose2& laser, const std::string& frame,
                                                const ros::Time& stamp, double angle_min,
                                                double angle_increment, int beams) {
  sensor_msgs::LaserScan::Ptr scan(new sensor_msgs::LaserScan);
  scan->header.stamp = stamp;
  scan->header.frame_id = frame;
  scan->angle_min = static_cast<float>(angle_min);
  scan->angle_increment = static_cast<float>(angle_increment);
  scan->angle_max = static_cast<float>(angle_min + (beams - 1) * angle_increment);
  scan->range_min = 0.05f;
  scan->range_max = 20.0f;
  scan->scan_time = 0.1f;
  for (int i = 0; i < beams; ++i)
    scan->ranges.push_back(
        static_cast<float>(rayCast(laser.x, laser.y, laser.yaw + angle_min + i * angle_increment)));
  return scan;
}

/// Condition waits with deadlines: callbacks change state under mutex() and call notify().
/// A stamp strictly after `last` (the wall clock can be coarse); `last` becomes it.
inline ros::Time nextStamp(ros::Time& last) {
  ros::Time stamp = ros::Time::now();
  if (stamp <= last) stamp = last + ros::Duration(0.001);
  last = stamp;
  return stamp;
}

/// tf odom -> base_link = `odometry` at `stamp`.
inline void sendOdometry(tf2_ros::TransformBroadcaster& tf, const core::Pose2& odometry,
                         const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = "odom";
  t.child_frame_id = "base_link";
  t.transform = ros_conversions::toTransformMsg(odometry);
  tf.sendTransform(t);
}

/// The static tf base_link -> laser.
inline void sendLaserMounting(tf2_ros::StaticTransformBroadcaster& tf,
                              const core::Pose2& laser_in_base) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = ros::Time::now();
  t.header.frame_id = "base_link";
  t.child_frame_id = "laser";
  t.transform = ros_conversions::toTransformMsg(laser_in_base);
  tf.sendTransform(t);
}

/// main() of a rostest: gtest and ROS set up, two spinner threads, all tests run.
inline int runRosTests(int argc, char** argv, const char* node_name) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, node_name);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  ros::shutdown();
  return result;
}

class Waiter {
 public:
  std::mutex& mutex() { return mutex_; }
  void notify() { cv_.notify_all(); }
  /// Waits until `done` holds (checked under the mutex) or `seconds` pass.
  bool waitFor(const std::function<bool()>& done, double seconds) {
    std::unique_lock<std::mutex> lock(mutex_);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    // Wakes on every notify and at least every 10 ms (for conditions nothing signals).
    while (!done()) {
      if (!ros::ok() || std::chrono::steady_clock::now() >= deadline) return done();
      cv_.wait_for(lock, std::chrono::milliseconds(10));
    }
    return true;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
};

/// Collects /rosout messages so a test can wait for a nodelet's log line.
class RosoutWatcher {
 public:
  explicit RosoutWatcher(ros::NodeHandle& nh, Waiter& waiter)
      : waiter_(waiter), sub_(nh.subscribe("/rosout", 1000, &RosoutWatcher::onLog, this)) {}
  /// True once a message containing `text` has been seen (waits up to `seconds`).
  bool waitForText(const std::string& text, double seconds) {
    return waiter_.waitFor(
        [&] {
          return std::any_of(lines_.begin(), lines_.end(), [&](const std::string& l) {
            return l.find(text) != std::string::npos;
          });
        },
        seconds);
  }
  std::size_t count(const std::string& text) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    return static_cast<std::size_t>(
        std::count_if(lines_.begin(), lines_.end(),
                      [&](const std::string& l) { return l.find(text) != std::string::npos; }));
  }

 private:
  void onLog(const rosgraph_msgs::Log::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    lines_.push_back(msg->msg);
    waiter_.notify();
  }
  Waiter& waiter_;
  std::vector<std::string> lines_;  // guarded by waiter_.mutex()
  ros::Subscriber sub_;
};

}  // namespace sparse_nav::room
