// The nodelet pipeline (LaserBridge + Slam in one manager, see slam_pipeline.test) fed with a
// synthetic room: static tf base_link -> laser, tf odom -> base_link (perfect odometry) and
// LaserScans ray-cast in an 8 x 6 m rectangle from a pose moving 5 cm per scan. Scans are sent
// in lock step (the next one after the pose for the last one arrived), and every wait is on a
// condition with a deadline. Bad input on the way: all-NaN, all-inf, all-max-range and empty
// scans (empty clouds, the odometry prior), mismatched ranges/angles (dropped), a laser frame
// without tf (skipped, warned), and time jumping back (map reset, said once).
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <set>

#include <nav_msgs/Path.h>

#include "room_world.hpp"
#include "sparse_nav/ros/conversions.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;

constexpr double kXMin = -3.0, kXMax = 5.0, kYMin = -2.0, kYMax = 4.0;  // 8 x 6 m room
constexpr int kBeams = 180;
const core::Pose2 kLaserInBase(0.2, 0.05, 0.1);

/// Distance from (x, y) along `angle` to the room's walls.
double rayCast(double x, double y, double angle) {
  const double dx = std::cos(angle), dy = std::sin(angle);
  double t = std::numeric_limits<double>::infinity();
  if (dx > 1e-12) t = std::min(t, (kXMax - x) / dx);
  if (dx < -1e-12) t = std::min(t, (kXMin - x) / dx);
  if (dy > 1e-12) t = std::min(t, (kYMax - y) / dy);
  if (dy < -1e-12) t = std::min(t, (kYMin - y) / dy);
  return t;
}

core::Pose2 truePose(int k) { return {0.05 * k, 0.01 * k, 0.004 * k}; }
/// Odometry that drifts: 6 % too long, and 0.003 rad of extra turn per scan (0.18 m and
/// 0.18 rad after 60 scans), so that the pose check tests the registration, not the odometry.
core::Pose2 odometryPose(int k) { return {0.053 * k, 0.0106 * k, 0.007 * k}; }

class Pipeline : public ::testing::Test {
 protected:
  void SetUp() override {
    scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("scan", 10);
    points_sub_ = nh_.subscribe("points", 100, &Pipeline::onPoints, this);
    pose_sub_ = nh_.subscribe("pose", 100, &Pipeline::onPose, this);
    map_sub_ = nh_.subscribe("map", 1, &Pipeline::onMap, this);
    map_points_sub_ = nh_.subscribe("map_points", 1, &Pipeline::onMapPoints, this);
    trajectory_sub_ = nh_.subscribe("trajectory", 1, &Pipeline::onTrajectory, this);
    geometry_msgs::TransformStamped laser;
    laser.header.stamp = ros::Time::now();
    laser.header.frame_id = "base_link";
    laser.child_frame_id = "laser";
    laser.transform = conv::toTransformMsg(kLaserInBase);
    laser.transform.translation.z = 0.3;
    static_broadcaster_.sendTransform(laser);
  }

  /// Sends odom -> base_link for pose k and a scan ray-cast from it, both at a fresh stamp.
  ros::Time sendScan(int k, const std::function<void(sensor_msgs::LaserScan&)>& spoil = {}) {
    const core::Pose2 base = truePose(k);
    // Stamps strictly increase even when the wall clock is coarse.
    ros::Time stamp = ros::Time::now() - time_offset_;
    if (stamp <= last_sent_) stamp = last_sent_ + ros::Duration(0.001);
    last_sent_ = stamp;
    geometry_msgs::TransformStamped odom;
    odom.header.stamp = stamp;
    odom.header.frame_id = "odom";
    odom.child_frame_id = "base_link";
    odom.transform = conv::toTransformMsg(odometryPose(k));
    tf_broadcaster_.sendTransform(odom);

    sensor_msgs::LaserScan::Ptr scan(new sensor_msgs::LaserScan);
    scan->header.stamp = stamp;
    scan->header.frame_id = "laser";
    scan->angle_min = -M_PI;
    scan->angle_increment = 2.0 * M_PI / kBeams;
    scan->angle_max = scan->angle_min + (kBeams - 1) * scan->angle_increment;
    scan->range_min = 0.05f;
    scan->range_max = 20.0f;
    scan->scan_time = 0.1f;
    const core::Pose2 laser = base * kLaserInBase;
    for (int i = 0; i < kBeams; ++i)
      scan->ranges.push_back(static_cast<float>(
          rayCast(laser.x, laser.y, laser.yaw + scan->angle_min + i * scan->angle_increment)));
    if (spoil) spoil(*scan);
    {
      std::lock_guard<std::mutex> lock(waiter_.mutex());
      truth_[stamp] = base;
    }
    scan_pub_.publish(scan);
    return stamp;
  }

  bool posed(const ros::Time& stamp) { return poses_.count(stamp) > 0; }

  void onPoints(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    ++points_received_;
    points_stamps_.insert(msg->header.stamp);
    last_points_frame_ = msg->header.frame_id;
    waiter_.notify();
  }
  void onPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    poses_[msg->header.stamp] = conv::fromPoseMsg(msg->pose.pose);
    waiter_.notify();
  }
  void onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    map_ = msg;
    waiter_.notify();
  }
  void onTrajectory(const nav_msgs::Path::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    trajectory_ = msg;
    waiter_.notify();
  }
  void onMapPoints(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    map_points_ = msg;
    waiter_.notify();
  }

  ros::NodeHandle nh_;
  ros::Publisher scan_pub_;
  ros::Subscriber points_sub_, pose_sub_, map_sub_, map_points_sub_, trajectory_sub_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_{tf_buffer_};
  ros::Time last_sent_;
  ros::Duration time_offset_;  ///< subtracted from now(): a bag that restarts
  room::Waiter waiter_;        // its mutex guards everything below (written by the callbacks)
  room::RosoutWatcher rosout_{nh_, waiter_};

  std::size_t points_received_ = 0;
  std::set<ros::Time> points_stamps_;
  std::string last_points_frame_;
  std::map<ros::Time, core::Pose2> poses_, truth_;
  nav_msgs::OccupancyGrid::ConstPtr map_;
  sensor_msgs::PointCloud2::ConstPtr map_points_;
  nav_msgs::Path::ConstPtr trajectory_;
};

TEST_F(Pipeline, MapsASyntheticRoomAndSurvivesBadScans) {
  ASSERT_TRUE(waiter_.waitFor([&] { return scan_pub_.getNumSubscribers() > 0; }, 30.0))
      << "LaserBridge never subscribed to scan";
  // The test's own subscriptions connect asynchronously too (a cloud published before the
  // points link is up is never seen here): wait for the publishers behind them.
  ASSERT_TRUE(waiter_.waitFor(
      [&] { return points_sub_.getNumPublishers() > 0 && pose_sub_.getNumPublishers() > 0; }, 30.0))
      << "points / pose publishers never connected to the test";

  // Warm-up: the robot stands at pose 0 until the whole chain (subscriptions, tf listeners) is
  // connected and a first pose comes back.
  bool connected = false;
  for (int attempt = 0; attempt < 100 && !connected; ++attempt) {
    const ros::Time stamp = sendScan(0);
    connected = waiter_.waitFor([&] { return posed(stamp) && points_stamps_.count(stamp); }, 0.3);
  }
  ASSERT_TRUE(connected) << "no pose for the first scans";
  {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    EXPECT_GT(points_received_, 0u);
    EXPECT_EQ(last_points_frame_, "base_link");
  }

  constexpr int kSteps = 60;
  ros::Time bad_stamp, no_tf_stamp;
  for (int k = 1; k <= kSteps; ++k) {
    if (k == 20) {
      // All-NaN: the bridge publishes an empty cloud, SLAM keeps the odometry prior.
      const ros::Time nan_stamp = sendScan(k, [](sensor_msgs::LaserScan& s) {
        std::fill(s.ranges.begin(), s.ranges.end(), std::numeric_limits<float>::quiet_NaN());
      });
      ASSERT_TRUE(waiter_.waitFor([&] { return posed(nan_stamp); }, 5.0))
          << "all-NaN scan stalled SLAM";
    }
    // All-inf (REP-117 "no return"), all-max-range and empty scans: empty clouds, and SLAM
    // keeps the odometry prior.
    const std::map<int, std::function<void(sensor_msgs::LaserScan&)>> empty_clouds = {
        {10,
         [](sensor_msgs::LaserScan& s) {
           std::fill(s.ranges.begin(), s.ranges.end(), std::numeric_limits<float>::infinity());
         }},
        {15,
         [](sensor_msgs::LaserScan& s) {
           std::fill(s.ranges.begin(), s.ranges.end(), s.range_max);
         }},
        {25,
         [](sensor_msgs::LaserScan& s) {
           s.ranges.clear();
           s.angle_max = s.angle_min;
         }},
    };
    if (empty_clouds.count(k)) {
      const ros::Time empty_stamp = sendScan(k, empty_clouds.at(k));
      ASSERT_TRUE(waiter_.waitFor([&] { return posed(empty_stamp); }, 5.0)) << "empty cloud " << k;
    }
    if (k == 30) {
      // Mismatched ranges / angles: dropped by the bridge (no cloud, no pose).
      bad_stamp = sendScan(k, [](sensor_msgs::LaserScan& s) { s.ranges.resize(100); });
    }
    if (k == 35) {
      // A laser frame nobody publishes tf for: skipped with a (throttled) warning.
      no_tf_stamp = sendScan(k, [](sensor_msgs::LaserScan& s) { s.header.frame_id = "nowhere"; });
    }
    const ros::Time stamp = sendScan(k);
    ASSERT_TRUE(waiter_.waitFor([&] { return posed(stamp); }, 5.0)) << "no pose for scan " << k;
    if (k == 30) {
      // Clouds on one topic arrive in order: once the next scan's cloud is here, the bad scan's
      // cloud would have been too.
      ASSERT_TRUE(waiter_.waitFor([&] { return points_stamps_.count(stamp) > 0; }, 5.0));
      std::lock_guard<std::mutex> lock(waiter_.mutex());
      EXPECT_EQ(points_stamps_.count(bad_stamp), 0u) << "the mismatched scan was not dropped";
    }
    if (k == 35) {
      ASSERT_TRUE(waiter_.waitFor([&] { return points_stamps_.count(stamp) > 0; }, 5.0));
      {
        std::lock_guard<std::mutex> lock(waiter_.mutex());
        EXPECT_EQ(points_stamps_.count(no_tf_stamp), 0u) << "a scan without tf was published";
      }
      EXPECT_TRUE(rosout_.waitForText("no tf base_link <- nowhere", 10.0));
    }
  }

  // Every pose within 0.1 m of the truth.
  {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    double worst = 0.0, worst_yaw = 0.0;
    for (const auto& [stamp, pose] : poses_) {
      ASSERT_TRUE(truth_.count(stamp)) << "pose for a stamp never sent";
      const core::Pose2& t = truth_.at(stamp);
      worst = std::max(worst, std::hypot(pose.x - t.x, pose.y - t.y));
      worst_yaw = std::max(worst_yaw, std::abs(core::normalizeAngle(pose.yaw - t.yaw)));
    }
    std::cout << "worst pose error " << worst << " m, " << worst_yaw << " rad over "
              << poses_.size() << " poses\n";
    EXPECT_LT(worst, 0.1);
    EXPECT_LT(worst_yaw, 0.05);
    EXPECT_GE(poses_.size(), static_cast<std::size_t>(kSteps + 1));
  }

  // tf map -> odom: the correction of the odometry's drift at the last scan.
  std::string error;
  ASSERT_TRUE(tf_buffer_.canTransform("map", "odom", ros::Time(0), ros::Duration(10.0), &error))
      << error;
  const core::Pose2 map_odom =
      conv::fromTransformMsg(tf_buffer_.lookupTransform("map", "odom", ros::Time(0)).transform);
  const core::Pose2 expected = truePose(kSteps) * odometryPose(kSteps).inverse();
  EXPECT_LT(std::hypot(map_odom.x - expected.x, map_odom.y - expected.y), 0.1);
  EXPECT_LT(std::abs(core::normalizeAngle(map_odom.yaw - expected.yaw)), 0.05);

  // The latched map and map points, after the last insertion.
  // (The timer publishes only changed maps; wait for one that holds the room.)
  ASSERT_TRUE(waiter_.waitFor(
      [&] { return map_ && map_points_ && map_->info.width > 100 && map_points_->width > 50; },
      10.0))
      << "map / map_points missing or empty";
  std::unique_lock<std::mutex> lock(waiter_.mutex());
  EXPECT_EQ(map_->header.frame_id, "map");
  EXPECT_GT(map_->info.width, 100u);  // > 5 m at 0.05 m
  EXPECT_GT(map_->info.height, 80u);
  EXPECT_GT(std::count(map_->data.begin(), map_->data.end(), 100), 50);
  EXPECT_GT(std::count(map_->data.begin(), map_->data.end(), 0), 1000);
  EXPECT_EQ(map_points_->header.frame_id, "map");
  EXPECT_GT(map_points_->width, 50u);
  lock.unlock();

  // Time jumps back 100 s (a bag restarted): the map is reset, once, and SLAM goes on.
  const ros::Time old_timeline = last_sent_ - ros::Duration(50.0);  // jumped stamps are older
  time_offset_ = ros::Duration(100.0);
  last_sent_ = ros::Time();
  bool resumed = false;  // the first clouds may wait for odometry of the new timeline
  for (int attempt = 0; attempt < 50 && !resumed; ++attempt) {
    const ros::Time stamp = sendScan(kSteps);
    resumed = waiter_.waitFor([&] { return posed(stamp); }, 0.5);
  }
  ASSERT_TRUE(resumed) << "no pose after the time jump";
  for (int k = kSteps + 1; k <= kSteps + 3; ++k) {
    const ros::Time stamp = sendScan(k);
    ASSERT_TRUE(waiter_.waitFor([&] { return posed(stamp); }, 5.0))
        << "no pose after the jump " << k;
  }
  EXPECT_TRUE(rosout_.waitForText("time jumped back", 5.0));
  EXPECT_EQ(rosout_.count("time jumped back"), 1u) << "the jump must be reported once";
  // The published trajectory holds the new timeline only.
  EXPECT_TRUE(waiter_.waitFor(
      [&] {
        return trajectory_ && !trajectory_->poses.empty() && trajectory_->poses.size() <= 60 &&
               trajectory_->poses.front().header.stamp < old_timeline &&
               trajectory_->poses.back().header.stamp == last_sent_;
      },
      10.0))
      << "trajectory not reset by the time jump";

  // ~reset forgets the map: the next published map and map_points are empty.
  std_srvs::Trigger reset;
  ASSERT_TRUE(ros::service::waitForService("slam/reset", ros::Duration(5.0)));
  ASSERT_TRUE(ros::service::call("slam/reset", reset));
  EXPECT_TRUE(reset.response.success);
  EXPECT_TRUE(
      waiter_.waitFor([&] { return map_->info.width == 0 && map_points_->width == 0; }, 10.0))
      << "no empty map after reset";
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  return sparse_nav::room::runRosTests(argc, argv, "slam_pipeline_test");
}
