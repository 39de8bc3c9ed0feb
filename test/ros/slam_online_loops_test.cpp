// The Slam's online loop closure (see slam_online_loops.test): two laps round the room in lock
// step; the worker's ~graph (keyframes, sequential and loop edges) and ~corrections arrive, the
// log reports the correction, the poses stay on the truth, ~optimize still answers, and no
// callback threw.
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/UInt64.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <iostream>
#include <map>
#include <string>

#include "room_world.hpp"
#include "sparse_nav/ros/conversions.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;

const core::Pose2 kLaserInBase(0.2, 0.05, 0.1);
constexpr double kRadius = 1.5, kStep = 0.05;  // m: a circle round (0, 1), 5 cm a scan

core::Pose2 truePose(int k) {
  const double a = kStep * k / kRadius - M_PI / 2;
  return {kRadius * std::cos(a), 1.0 + kRadius * std::sin(a), a + M_PI / 2};
}
// The odometry's scale is 3 % off: the front end has something to correct.
core::Pose2 odometryPose(int k) {
  const core::Pose2 t = truePose(k);
  return {1.03 * t.x, 1.03 * (t.y - 1.0), t.yaw};
}

class OnlineLoops : public ::testing::Test {
 protected:
  void SetUp() override {
    scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("scan", 10);
    pose_sub_ = nh_.subscribe("pose", 100, &OnlineLoops::onPose, this);
    graph_sub_ = nh_.subscribe("slam/graph", 10, &OnlineLoops::onGraph, this);
    corrections_sub_ = nh_.subscribe("slam/corrections", 10, &OnlineLoops::onCorrection, this);
    exceptions_sub_ =
        nh_.subscribe("slam/callback_exceptions", 10, &OnlineLoops::onExceptions, this);
    room::sendLaserMounting(static_broadcaster_, kLaserInBase);
  }

  bool step(int k) { return stepWithin(k, 10.0); }
  bool stepWithin(int k, double seconds) {
    const ros::Time stamp = room::nextStamp(last_sent_);
    room::sendOdometry(tf_broadcaster_, odometryPose(k), stamp);
    {
      std::lock_guard<std::mutex> lock(waiter_.mutex());
      truth_[stamp] = truePose(k);
    }
    scan_pub_.publish(room::simulateScan(truePose(k) * kLaserInBase, "laser", stamp, -M_PI,
                                         2.0 * M_PI / 180, 180));
    return waiter_.waitFor([&] { return poses_.count(stamp) > 0; }, seconds);
  }

  void onPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    poses_[msg->header.stamp] = conv::fromPoseMsg(msg->pose.pose);
    waiter_.notify();
  }
  void onGraph(const visualization_msgs::MarkerArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    for (const auto& m : msg->markers) {
      if (m.ns == "keyframes") keyframes_ = m.points.size();
      if (m.ns == "sequential edges") sequential_points_ = m.points.size();
      if (m.ns == "loop edges") loop_points_ = m.points.size();
    }
    waiter_.notify();
  }
  void onCorrection(const std_msgs::Float64MultiArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    corrections_.push_back(msg->data);
    waiter_.notify();
  }
  void onExceptions(const std_msgs::UInt64::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    exceptions_ = msg->data;
  }

  ros::NodeHandle nh_;
  room::Waiter waiter_;
  room::RosoutWatcher rosout_{nh_, waiter_};
  ros::Publisher scan_pub_;
  ros::Subscriber pose_sub_, graph_sub_, corrections_sub_, exceptions_sub_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  ros::Time last_sent_;
  // Guarded by waiter_.mutex().
  std::map<ros::Time, core::Pose2> poses_, truth_;
  std::size_t keyframes_ = 0, sequential_points_ = 0, loop_points_ = 0;
  std::vector<std::vector<double>> corrections_;
  std::uint64_t exceptions_ = 0;
};

TEST_F(OnlineLoops, GraphCorrectionsAndNoException) {
  const int laps_scans = static_cast<int>(2.3 * 2.0 * M_PI * kRadius / kStep);
  ASSERT_TRUE(waiter_.waitFor([&] { return scan_pub_.getNumSubscribers() > 0; }, 30.0));
  bool connected = false;  // the first scans may go before the pipeline is connected
  for (int attempt = 0; attempt < 100 && !connected; ++attempt) connected = stepWithin(0, 0.3);
  ASSERT_TRUE(connected) << "no pose for the first scans";
  for (int k = 1; k < laps_scans; ++k) ASSERT_TRUE(step(k)) << "no pose for scan " << k;
  // The worker runs behind the scans: wait for it.
  EXPECT_TRUE(waiter_.waitFor([&] { return !corrections_.empty(); }, 30.0))
      << "no correction on slam/corrections";
  EXPECT_TRUE(waiter_.waitFor([&] { return loop_points_ > 0; }, 10.0)) << "no loop edge";
  EXPECT_TRUE(rosout_.waitForText("online back end: correction", 10.0));
  {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    EXPECT_GT(keyframes_, 20u);
    EXPECT_EQ(sequential_points_, 2 * (keyframes_ - 1));
    EXPECT_EQ(loop_points_ % 2, 0u);
    ASSERT_FALSE(corrections_.empty());
    const std::vector<double>& c = corrections_.front();
    ASSERT_EQ(c.size(), 10u);  // [time, jump m, jump rad, dx, dy, dyaw, loops, keyframes, ms, ms]
    EXPECT_TRUE(std::isfinite(c[1]) && c[1] >= 0.0);
    EXPECT_GT(c[6], 0.0);
    EXPECT_LT(c[1], 0.5);  // a correction in a room without drift is small
    // Tracking stayed on the truth, corrections and all.
    double worst = 0.0;
    const core::Pose2 align = poses_.begin()->second * truth_.at(poses_.begin()->first).inverse();
    for (const auto& [stamp, pose] : poses_) {
      // The map frame: where the Slam put the first scan (the first odometry pose).
      const core::Pose2 t = align * truth_.at(stamp);
      worst = std::max(worst, std::hypot(pose.x - t.x, pose.y - t.y));
    }
    EXPECT_LT(worst, 0.15);
    std::cout << corrections_.size() << " corrections, first " << c[1] << " m, " << keyframes_
              << " keyframes, " << loop_points_ / 2 << " loop edges, worst pose error " << worst
              << " m\n";
  }
  // ~optimize still works beside the online back end.
  std_srvs::Trigger optimize;
  ASSERT_TRUE(ros::service::waitForService("slam/optimize", ros::Duration(10.0)));
  ASSERT_TRUE(ros::service::call("slam/optimize", optimize));
  std::cout << "slam/optimize: " << optimize.response.message << "\n";
  EXPECT_TRUE(optimize.response.success) << optimize.response.message;
  EXPECT_NE(optimize.response.message.find("p99"), std::string::npos);
  // Tracking goes on after both.
  for (int k = laps_scans; k < laps_scans + 20; ++k) ASSERT_TRUE(step(k));
  ros::Duration(0.5).sleep();
  std::lock_guard<std::mutex> lock(waiter_.mutex());
  EXPECT_EQ(exceptions_, 0u);
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  return sparse_nav::room::runRosTests(argc, argv, "slam_online_loops_test");
}
