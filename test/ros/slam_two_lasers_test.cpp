// Two lasers (see slam_two_lasers.test): a front laser 0.3 m ahead and a rear one 0.25 m behind
// the base, turned by pi, each seeing 180 deg. Each step sends odometry, the front scan at t and
// the rear scan at t + 1 ms (with time_increment, so the rear bridge de-skews over its sweep).
// Checked: each cloud carries its laser's origin (vp_x, vp_y), Slam registers one pose per
// instant (merged), the poses follow the truth, and the map holds both the wall ahead and the
// wall behind (neither laser alone sees both).
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <cmath>
#include <iostream>
#include <map>
#include <vector>

#include "room_world.hpp"
#include "sparse_nav/ros/conversions.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;

const core::Pose2 kFront(0.3, 0.0, 0.0), kRear(-0.25, 0.05, M_PI);
constexpr double kRearDelay = 0.001, kTimeIncrement = 1e-5;  // s

core::Pose2 truePose(int k) { return {0.05 * k, 0.01 * k, 0.004 * k}; }
core::Pose2 odometryPose(int k) { return {0.053 * k, 0.0106 * k, 0.007 * k}; }

class TwoLasers : public ::testing::Test {
 protected:
  void SetUp() override {
    front_pub_ = nh_.advertise<sensor_msgs::LaserScan>("scan_front", 10);
    rear_pub_ = nh_.advertise<sensor_msgs::LaserScan>("scan_rear", 10);
    points_sub_ = nh_.subscribe("points", 100, &TwoLasers::onPoints, this);
    pose_sub_ = nh_.subscribe("pose", 100, &TwoLasers::onPose, this);
    map_points_sub_ = nh_.subscribe("map_points", 1, &TwoLasers::onMapPoints, this);
    std::vector<geometry_msgs::TransformStamped> mounts(2);
    for (int i = 0; i < 2; ++i) {
      mounts[i].header.stamp = ros::Time::now();
      mounts[i].header.frame_id = "base_link";
      mounts[i].child_frame_id = i == 0 ? "laser_front" : "laser_rear";
      mounts[i].transform = conv::toTransformMsg(i == 0 ? kFront : kRear);
    }
    static_broadcaster_.sendTransform(mounts);
  }

  /// Odometry at t, t + delay and past the rear sweep; front scan at t, rear at t + delay.
  ros::Time sendStep(int k) {
    ros::Time stamp = ros::Time::now();
    if (stamp <= last_sent_) stamp = last_sent_ + ros::Duration(0.01);
    last_sent_ = stamp;
    std::vector<geometry_msgs::TransformStamped> odom(3);
    const double offsets[3] = {0.0, kRearDelay, kRearDelay + 0.003};
    for (int i = 0; i < 3; ++i) {
      odom[i].header.stamp = stamp + ros::Duration(offsets[i]);
      odom[i].header.frame_id = "odom";
      odom[i].child_frame_id = "base_link";
      odom[i].transform = conv::toTransformMsg(odometryPose(k));
    }
    tf_broadcaster_.sendTransform(odom);
    {
      std::lock_guard<std::mutex> lock(waiter_.mutex());
      truth_[stamp] = truePose(k);
    }
    const double inc = M_PI / 180;
    front_pub_.publish(
        room::simulateScan(truePose(k) * kFront, "laser_front", stamp, -M_PI / 2, inc, 181));
    sensor_msgs::LaserScan::Ptr rear = room::simulateScan(
        truePose(k) * kRear, "laser_rear", stamp + ros::Duration(kRearDelay), -M_PI / 2, inc, 181);
    rear->time_increment = static_cast<float>(kTimeIncrement);
    rear_pub_.publish(rear);
    return stamp;
  }

  void onPoints(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    Eigen::Vector2d vp;
    if (!conv::viewpointOf(*msg, vp)) return;
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    viewpoints_.push_back(vp);
    waiter_.notify();
  }
  void onPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    poses_[msg->header.stamp] = conv::fromPoseMsg(msg->pose.pose);
    waiter_.notify();
  }
  void onMapPoints(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    std::vector<Eigen::Vector2d> points;
    if (!conv::fromPointCloud2(*msg, points)) return;
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    map_points_ = points;
    waiter_.notify();
  }

  ros::NodeHandle nh_;
  room::Waiter waiter_;
  room::RosoutWatcher rosout_{nh_, waiter_};
  ros::Publisher front_pub_, rear_pub_;
  ros::Subscriber points_sub_, pose_sub_, map_points_sub_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  ros::Time last_sent_;
  // Guarded by waiter_.mutex().
  std::vector<Eigen::Vector2d> viewpoints_, map_points_;
  std::map<ros::Time, core::Pose2> poses_, truth_;
};

TEST_F(TwoLasers, MergedCloudsMapBothSides) {
  ASSERT_TRUE(waiter_.waitFor(
      [&] { return front_pub_.getNumSubscribers() > 0 && rear_pub_.getNumSubscribers() > 0; },
      30.0));
  // The test's own links connect asynchronously too: a cloud sent before they are up is never
  // counted here (the count below expects every one). Both bridges share one link (one node).
  ASSERT_TRUE(waiter_.waitFor(
      [&] { return points_sub_.getNumPublishers() > 0 && pose_sub_.getNumPublishers() > 0; }, 30.0))
      << "the bridges / SLAM never connected to the test";
  bool connected = false;
  for (int attempt = 0; attempt < 100 && !connected; ++attempt) {
    const ros::Time stamp = sendStep(0);
    connected = waiter_.waitFor([&] { return poses_.count(stamp) > 0; }, 0.3);
  }
  ASSERT_TRUE(connected) << "no pose for the first steps (" << poses_.size() << " poses, "
                         << viewpoints_.size() << " clouds)";
  const ros::Time start = last_sent_;
  for (int k = 1; k <= 30; ++k) {
    const ros::Time stamp = sendStep(k);
    ASSERT_TRUE(waiter_.waitFor([&] { return poses_.count(stamp) > 0; }, 10.0)) << "step " << k;
  }
  {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    // One pose per instant, at the front (first) cloud's stamp: the rear stamps never appear.
    for (const auto& [stamp, pose] : poses_) EXPECT_TRUE(truth_.count(stamp)) << stamp;
    double worst = 0.0;
    for (auto it = poses_.lower_bound(start); it != poses_.end(); ++it) {
      const core::Pose2& t = truth_.at(it->first);
      worst = std::max(worst, std::hypot(it->second.x - t.x, it->second.y - t.y));
    }
    std::cout << "two lasers: worst pose error " << worst << " m over " << poses_.size()
              << " poses\n";
    EXPECT_LT(worst, 0.1);
  }
  // Every cloud of the 31 steps reaches the test too, though the last ones may come after the
  // last pose (one link per topic, no order across topics).
  std::size_t front = 0, rear = 0;
  waiter_.waitFor(
      [&] {
        front = rear = 0;
        for (const Eigen::Vector2d& vp : viewpoints_) {
          front += (vp - kFront.translation()).norm() < 1e-4;
          rear += (vp - kRear.translation()).norm() < 1e-4;
        }
        return front >= 31 && rear >= 31;
      },
      5.0);
  {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    EXPECT_GE(front, 31u);
    EXPECT_GE(rear, 31u);
    EXPECT_EQ(front + rear, viewpoints_.size()) << "a cloud with a wrong viewpoint";
  }
  EXPECT_TRUE(waiter_.waitFor(
      [&] {
        bool ahead = false, behind = false;
        for (const Eigen::Vector2d& p : map_points_) {
          ahead = ahead || p.x() > room::kXMax - 0.2;
          behind = behind || p.x() < room::kXMin + 0.2;
        }
        return ahead && behind;
      },
      10.0))
      << "the map lacks the wall ahead or the wall behind";
  EXPECT_EQ(rosout_.count("without de-skew"), 0u) << "the rear bridge could not de-skew";
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  return sparse_nav::room::runRosTests(argc, argv, "slam_two_lasers_test");
}
