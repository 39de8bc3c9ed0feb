// ~save_map / ~load_map of the mapping Slam (see slam_services.test): saving into a missing
// directory, loading missing / garbage / truncated / bit-flipped files (false + reason, live map
// untouched: a save afterwards gives the same map), and the save -> reset -> load -> save round
// trip (byte-identical), then mapping on in the loaded map; ~optimize mid-run (tracking goes on)
// and refused on a loaded map. Scans are sent in lock step; every
// wait is on a condition with a deadline.
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <sparse_nav/LoadMap.h>
#include <sparse_nav/Relocalize.h>
#include <sparse_nav/SaveMap.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <sys/stat.h>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <string>

#include "room_world.hpp"
#include "sparse_nav/io/atomic_file.hpp"
#include "sparse_nav/io/map_file.hpp"
#include "sparse_nav/ros/conversions.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;

const std::string kDir = "/tmp/sparse_nav_slam_services_test";
/// ~map_file in the launch file (a name of its own per run).
std::string defaultFile() {
  std::string path;
  ros::param::get("/slam/map_file", path);
  return path;
}
const core::Pose2 kLaserInBase(0.2, 0.05, 0.1);

core::Pose2 truePose(int k) { return {0.05 * k, 0.01 * k, 0.004 * k}; }
core::Pose2 odometryPose(int k) { return {0.053 * k, 0.0106 * k, 0.007 * k}; }

class Services : public ::testing::Test {
 protected:
  void SetUp() override {
    ::mkdir(kDir.c_str(), 0755);
    scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("scan", 10);
    pose_sub_ = nh_.subscribe("pose", 100, &Services::onPose, this);
    map_points_sub_ = nh_.subscribe("map_points", 1, &Services::onMapPoints, this);
    room::sendLaserMounting(static_broadcaster_, kLaserInBase);
  }

  ros::Time sendScan(int k) {
    const ros::Time stamp = room::nextStamp(last_sent_);
    room::sendOdometry(tf_broadcaster_, odometryPose(k), stamp);
    {
      std::lock_guard<std::mutex> lock(waiter_.mutex());
      truth_[stamp] = truePose(k);
    }
    scan_pub_.publish(room::simulateScan(truePose(k) * kLaserInBase, "laser", stamp, -M_PI,
                                         2.0 * M_PI / 180, 180));
    return stamp;
  }

  /// Sends scan k and waits for its pose.
  bool step(int k) {
    const ros::Time stamp = sendScan(k);
    return waiter_.waitFor([&] { return poses_.count(stamp) > 0; }, 10.0);
  }

  double worstError(const std::map<ros::Time, core::Pose2>& poses, const ros::Time& since) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    double worst = 0.0;
    for (auto it = poses.lower_bound(since); it != poses.end(); ++it) {
      const core::Pose2& t = truth_.at(it->first);
      worst = std::max(worst, std::hypot(it->second.x - t.x, it->second.y - t.y));
    }
    return worst;
  }

  template <typename Srv>
  Srv call(const std::string& service, const std::string& path) {
    Srv srv;
    srv.request.path = path;
    EXPECT_TRUE(ros::service::waitForService(service, ros::Duration(10.0))) << service;
    EXPECT_TRUE(ros::service::call(service, srv)) << service;
    std::cout << service << "('" << path << "'): " << (srv.response.success ? "true" : "false")
              << ", " << srv.response.message << "\n";
    return srv;
  }

  void onPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    poses_[msg->header.stamp] = conv::fromPoseMsg(msg->pose.pose);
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
  ros::Publisher scan_pub_;
  ros::Subscriber pose_sub_, map_points_sub_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  ros::Time last_sent_;
  // Guarded by waiter_.mutex().
  std::map<ros::Time, core::Pose2> poses_, truth_;
  long map_points_ = -1;
};

void expectSameMap(const core::MapSnapshot& a, const core::MapSnapshot& b) {
  ASSERT_EQ(a.points.size(), b.points.size());
  ASSERT_EQ(a.keyframes.size(), b.keyframes.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].x, b.points[i].x);
    EXPECT_EQ(a.points[i].y, b.points[i].y);
  }
}

TEST_F(Services, SaveLoadFailuresAndRoundTrip) {
  ASSERT_TRUE(waiter_.waitFor([&] { return scan_pub_.getNumSubscribers() > 0; }, 30.0));
  bool connected = false;
  for (int attempt = 0; attempt < 100 && !connected; ++attempt) {
    const ros::Time stamp = sendScan(0);
    connected = waiter_.waitFor([&] { return poses_.count(stamp) > 0; }, 0.3);
  }
  ASSERT_TRUE(connected) << "no pose for the first scans";

  for (int k = 1; k <= 40; ++k) ASSERT_TRUE(step(k)) << "scan " << k;
  EXPECT_LT(worstError(poses_, ros::Time(0)), 0.1);

  // ~optimize: the batch pass over the run so far; tracking goes on in the rebuilt map.
  std_srvs::Trigger optimize;
  ASSERT_TRUE(ros::service::waitForService("slam/optimize", ros::Duration(10.0)));
  ASSERT_TRUE(ros::service::call("slam/optimize", optimize));
  std::cout << "slam/optimize: " << optimize.response.message << "\n";
  EXPECT_TRUE(optimize.response.success) << optimize.response.message;
  EXPECT_NE(optimize.response.message.find(" scans, "), std::string::npos);
  const ros::Time optimized = last_sent_ + ros::Duration(0.0005);
  for (int k = 41; k <= 43; ++k) ASSERT_TRUE(step(k)) << "scan " << k;
  EXPECT_LT(worstError(poses_, optimized), 0.1);

  // Saving into a missing directory: false, with the reason.
  const SaveMap missing_dir = call<SaveMap>("slam/save_map", kDir + "/no/such/dir/map.snavmap");
  EXPECT_FALSE(missing_dir.response.success);
  EXPECT_NE(missing_dir.response.message.find("no/such/dir"), std::string::npos);
  EXPECT_NE(missing_dir.response.message.find("No such file"), std::string::npos);

  // Empty path = ~map_file.
  std::remove(defaultFile().c_str());
  const SaveMap saved = call<SaveMap>("slam/save_map", "");
  ASSERT_TRUE(saved.response.success);
  const core::MapSnapshot live = io::loadMap(defaultFile());
  EXPECT_GT(live.points.size(), 100u);

  // load_map of a missing, a garbage and a truncated file: false + reason, live map untouched.
  const LoadMap no_file = call<LoadMap>("slam/load_map", kDir + "/does_not_exist.snavmap");
  EXPECT_FALSE(no_file.response.success);
  EXPECT_NE(no_file.response.message.find("does_not_exist"), std::string::npos);
  const std::string garbage = kDir + "/garbage.snavmap";
  io::writeFileAtomically(garbage, "this is not a map file at all, just text\n");
  const LoadMap bad_magic = call<LoadMap>("slam/load_map", garbage);
  EXPECT_FALSE(bad_magic.response.success);
  EXPECT_FALSE(bad_magic.response.message.empty());
  const std::string truncated = kDir + "/truncated.snavmap";
  const std::string bytes = io::readFileBytes(defaultFile());
  io::writeFileAtomically(truncated, bytes.substr(0, bytes.size() / 2));
  const LoadMap cut = call<LoadMap>("slam/load_map", truncated);
  EXPECT_FALSE(cut.response.success);
  EXPECT_FALSE(cut.response.message.empty());
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x40;  // one bit inside the points: the CRC catches it
  io::writeFileAtomically(kDir + "/flipped.snavmap", flipped);
  EXPECT_FALSE(call<LoadMap>("slam/load_map", kDir + "/flipped.snavmap").response.success);
  const std::string after = kDir + "/after_failures.snavmap";
  ASSERT_TRUE(call<SaveMap>("slam/save_map", after).response.success);
  expectSameMap(io::loadMap(after), live);

  // Round trip: reset (the published map empties), load ~map_file, same map comes back.
  std_srvs::Trigger reset;
  ASSERT_TRUE(ros::service::call("slam/reset", reset));
  ASSERT_TRUE(waiter_.waitFor([&] { return map_points_ == 0; }, 10.0)) << "no empty map";
  const LoadMap loaded = call<LoadMap>("slam/load_map", "");
  ASSERT_TRUE(loaded.response.success);
  EXPECT_TRUE(
      waiter_.waitFor([&] { return map_points_ == static_cast<long>(live.points.size()); }, 10.0))
      << "map_points after load_map: " << map_points_;
  const std::string round = kDir + "/round_trip.snavmap";
  ASSERT_TRUE(call<SaveMap>("slam/save_map", round).response.success);
  expectSameMap(io::loadMap(round), live);
  EXPECT_EQ(io::readFileBytes(round), bytes) << "save(load(save)) differs from save";

  // Mapping mode continues a loaded map with its record of scans (format 2): ~optimize corrects
  // the file's scans. (A file without a record is refused: slam_continue.test.)
  const std::size_t recorded = io::loadMapFile(defaultFile()).scans.size();
  ASSERT_GT(recorded, 0u);
  std_srvs::Trigger continued;
  ASSERT_TRUE(ros::service::call("slam/optimize", continued));
  EXPECT_TRUE(continued.response.success) << continued.response.message;
  EXPECT_EQ(continued.response.message.rfind(std::to_string(recorded) + " scans", 0), 0u)
      << continued.response.message;

  // ~relocalize: a bad hint is refused; a good one starts a search that the next scans answer.
  Relocalize bad;
  bad.request.use_hint = true;
  bad.request.radius = -1.0;
  bad.request.yaw_tolerance = 0.5;
  ASSERT_TRUE(ros::service::call("slam/relocalize", bad));
  EXPECT_FALSE(bad.response.success);
  Relocalize hinted;
  hinted.request.use_hint = true;
  hinted.request.x = truePose(44).x + 0.5;
  hinted.request.y = truePose(44).y - 0.3;
  hinted.request.yaw = truePose(44).yaw + 0.2;
  hinted.request.radius = 1.5;
  hinted.request.yaw_tolerance = 0.5;
  ASSERT_TRUE(ros::service::call("slam/relocalize", hinted));
  EXPECT_TRUE(hinted.response.success) << hinted.response.message;

  // Mapping goes on in the loaded map: the search finds the robot and the registrations confirm
  // it (without the request, tracking would restart at the odometry pose, 0.13 m and 0.12 rad
  // off here, and the registration would put it back).
  const ros::Time resumed = last_sent_ + ros::Duration(0.0005);
  for (int k = 44; k <= 48; ++k) ASSERT_TRUE(step(k)) << "scan " << k;
  EXPECT_LT(worstError(poses_, resumed), 0.1);
  EXPECT_TRUE(rosout_.waitForText("Slam: relocalized at", 5.0)) << "no relocalization logged";
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  return sparse_nav::room::runRosTests(argc, argv, "slam_services_test");
}
