// Localization mode (see slam_localization.test). The map is built in-process by the core
// Mapper from the first 6 poses of the drive with only the front half of the laser (so it
// misses the room behind the robot: a mapping Slam would add points there) and saved; the
// odometry frame is 3 m and 0.5 rad away from that map, so the Slam can only localize once
// rviz-style initialpose tells it where the robot is. Checked: clouds before a map are skipped
// (and said so), ~load_map publishes the loaded map, poses follow the truth, the map does not
// grow, ~reset is refused; the trajectory kept and published is bounded by trajectory_max_poses
// (20 in the .test): the newest poses only.
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <sparse_nav/LoadMap.h>
#include <sparse_nav/SaveMap.h>
#include <std_srvs/Trigger.h>
#include <sys/stat.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <cmath>
#include <iostream>
#include <map>
#include <string>

#include "room_world.hpp"
#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/io/map_file.hpp"
#include "sparse_nav/ros/conversions.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;

const std::string kDir = "/tmp/sparse_nav_slam_localization_test";
const core::Pose2 kLaserInBase(0.2, 0.05, 0.1);
const core::Pose2 kOdomOffset(3.0, 0.0, 0.5);  // odom frame origin, seen from the map

core::Pose2 truePose(int k) { return {0.05 * k, 0.01 * k, 0.004 * k}; }
/// Odometry in its own frame: offset from the map, and drifting.
core::Pose2 odometryPose(int k) {
  return kOdomOffset.inverse() * core::Pose2(0.053 * k, 0.0106 * k, 0.007 * k);
}

sensor_msgs::LaserScan::Ptr scanAt(int k, const ros::Time& stamp, bool front_only = false) {
  const double inc = 2.0 * M_PI / 180;
  return front_only
             ? room::simulateScan(truePose(k) * kLaserInBase, "laser", stamp, -M_PI / 2, inc, 91)
             : room::simulateScan(truePose(k) * kLaserInBase, "laser", stamp, -M_PI, inc, 180);
}

class Localization : public ::testing::Test {
 protected:
  void SetUp() override {
    ::mkdir(kDir.c_str(), 0755);
    scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("scan", 10);
    initial_pose_pub_ =
        nh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("initialpose", 1, true);
    pose_sub_ = nh_.subscribe("pose", 100, &Localization::onPose, this);
    map_points_sub_ = nh_.subscribe("map_points", 1, &Localization::onMapPoints, this);
    trajectory_sub_ = nh_.subscribe("trajectory", 1, &Localization::onTrajectory, this);
    room::sendLaserMounting(static_broadcaster_, kLaserInBase);
  }

  ros::Time sendScan(int k) {
    const ros::Time stamp = room::nextStamp(last_sent_);
    room::sendOdometry(tf_broadcaster_, odometryPose(k), stamp);
    {
      std::lock_guard<std::mutex> lock(waiter_.mutex());
      truth_[stamp] = truePose(k);
    }
    scan_pub_.publish(scanAt(k, stamp));
    return stamp;
  }

  void onPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    poses_[msg->header.stamp] = conv::fromPoseMsg(msg->pose.pose);
    waiter_.notify();
  }
  void onTrajectory(const nav_msgs::Path::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    trajectory_ = msg;
    waiter_.notify();
  }
  void onMapPoints(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    map_points_ = msg->width;
    waiter_.notify();
  }

  ros::NodeHandle nh_;
  room::Waiter waiter_;
  room::RosoutWatcher rosout_{nh_, waiter_};
  ros::Publisher scan_pub_, initial_pose_pub_;
  ros::Subscriber pose_sub_, map_points_sub_, trajectory_sub_;
  nav_msgs::Path::ConstPtr trajectory_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  ros::Time last_sent_;
  // Guarded by waiter_.mutex().
  std::map<ros::Time, core::Pose2> poses_, truth_;
  long map_points_ = -1;
};

TEST_F(Localization, LoadedMapInitialPoseNoInsertion) {
  // The map: the core mapper on poses 0..5, front half of the laser only (perfect odometry).
  core::Mapper builder{core::MapperConfig()};
  for (int k = 0; k <= 5; ++k) {
    core::LaserScan scan = conv::fromMsg(*scanAt(k, ros::Time(1.0 + k), true));
    scan.laser_in_base = kLaserInBase;
    builder.processScan(scan, truePose(k));
  }
  const core::MapSnapshot map = builder.snapshot();
  const std::string file = kDir + "/room.snavmap";
  io::saveMap(file, map);
  // What a mapping run with the whole laser would add.
  for (int k = 6; k <= 60; ++k) {
    core::LaserScan scan = conv::fromMsg(*scanAt(k, ros::Time(1.0 + k)));
    scan.laser_in_base = kLaserInBase;
    builder.processScan(scan, truePose(k));
  }
  ASSERT_GT(builder.map().size(), map.points.size() + 10) << "the test would not discriminate";

  ASSERT_TRUE(waiter_.waitFor([&] { return scan_pub_.getNumSubscribers() > 0; }, 30.0));
  // No map yet: clouds are skipped, with a warning.
  bool warned = false;
  for (int attempt = 0; attempt < 100 && !warned; ++attempt) {
    sendScan(0);
    warned = rosout_.waitForText("localization mode without a map", 0.3);
  }
  ASSERT_TRUE(warned);
  {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    EXPECT_TRUE(poses_.empty()) << "a pose without a map";
  }

  SaveMap save;  // nothing to save yet is still a valid (empty) map file
  LoadMap load;
  load.request.path = file;
  ASSERT_TRUE(ros::service::waitForService("slam/load_map", ros::Duration(10.0)));
  ASSERT_TRUE(ros::service::call("slam/load_map", load));
  ASSERT_TRUE(load.response.success) << load.response.message;
  ASSERT_TRUE(
      waiter_.waitFor([&] { return map_points_ == static_cast<long>(map.points.size()); }, 10.0))
      << "map_points after load_map: " << map_points_;

  ASSERT_TRUE(waiter_.waitFor([&] { return initial_pose_pub_.getNumSubscribers() > 0; }, 10.0));
  geometry_msgs::PoseWithCovarianceStamped initial;
  initial.header.frame_id = "map";
  initial.header.stamp = ros::Time::now();
  initial.pose.pose = conv::toPoseMsg(truePose(0));
  initial_pose_pub_.publish(initial);
  ASSERT_TRUE(rosout_.waitForText("tracking restarted at initialpose", 10.0));

  const ros::Time start = last_sent_ + ros::Duration(0.0005);
  std::vector<ros::Time> sent;
  for (int k = 0; k <= 60; ++k) {
    const ros::Time stamp = sendScan(k);
    sent.push_back(stamp);
    ASSERT_TRUE(waiter_.waitFor([&] { return poses_.count(stamp) > 0; }, 10.0)) << "scan " << k;
  }
  // The trajectory: at most trajectory_max_poses (20) poses, the newest of them, each the pose
  // published for its scan; in localization the older ones are gone from memory too (a
  // decimated whole run would start at the first scans).
  ASSERT_TRUE(waiter_.waitFor(
      [&] {
        return trajectory_ && !trajectory_->poses.empty() &&
               trajectory_->poses.back().header.stamp == sent.back();
      },
      10.0))
      << "no trajectory ending with the last scan";
  {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    const auto& path = trajectory_->poses;
    EXPECT_LE(path.size(), 20u);
    EXPECT_GE(path.size(), 10u);
    EXPECT_GE(path.front().header.stamp, sent[sent.size() - 26]) << "older poses kept";
    for (std::size_t i = 0; i < path.size(); ++i) {
      if (i > 0) {
        EXPECT_LT(path[i - 1].header.stamp, path[i].header.stamp);
      }
      const auto it = poses_.find(path[i].header.stamp);
      ASSERT_NE(it, poses_.end()) << "a trajectory pose at no published pose's stamp";
      EXPECT_NEAR(path[i].pose.position.x, it->second.x, 1e-6);
      EXPECT_NEAR(path[i].pose.position.y, it->second.y, 1e-6);
    }
  }
  double worst = 0.0;
  {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    for (auto it = poses_.lower_bound(start); it != poses_.end(); ++it) {
      const core::Pose2& t = truth_.at(it->first);
      worst = std::max(worst, std::hypot(it->second.x - t.x, it->second.y - t.y));
    }
  }
  std::cout << "localization: worst error " << worst << " m\n";
  EXPECT_LT(worst, 0.1);

  save.request.path = kDir + "/after.snavmap";
  ASSERT_TRUE(ros::service::call("slam/save_map", save));
  ASSERT_TRUE(save.response.success) << save.response.message;
  const core::MapSnapshot after = io::loadMap(save.request.path);
  EXPECT_EQ(after.points.size(), map.points.size()) << "localization inserted points";
  EXPECT_EQ(after.keyframes.size(), map.keyframes.size());

  std_srvs::Trigger reset;
  ASSERT_TRUE(ros::service::call("slam/reset", reset));
  EXPECT_FALSE(reset.response.success) << "localization mode must keep its map";
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  return sparse_nav::room::runRosTests(argc, argv, "slam_localization_test");
}
