// slam_continue.test: the Slam's map files across sessions. The test loads and unloads the Slam
// nodelet in the manager itself, so that one process sees several sessions:
//   1. a version 1 map file (the committed fixture) loads in mapping mode, ~optimize refuses
//      (no record of scans) with a reason, and ~save_map writes it as version 2;
//   2. session 1 maps part of a loop in the room with autosave_period 0.5 s: the autosave file
//      appears, loads, and holds every scan a period after the last one; unloading the Slam saves
//      it once more (the save on shutdown);
//   3. session 2 starts with map_file = that file and an odometry that starts anew in another
//      frame: it tracks in session 1's map frame from the saved pose, and its ~optimize covers
//      both sessions' scans (the published trajectory holds them all); the saved file marks the
//      odometry restart at the first scan of session 2.

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Path.h>
#include <nodelet/NodeletLoad.h>
#include <nodelet/NodeletUnload.h>
#include <sensor_msgs/PointCloud2.h>
#include <sparse_nav/SaveMap.h>
#include <std_srvs/Trigger.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <type_traits>

#include "room_world.hpp"
#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/map_file.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "wait_for.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;

const core::Pose2 kLaserInBase(0.2, 0.0, 0.0);

/// A loop round the room's pillar, 0.1 rad a scan (63 a lap).
core::Pose2 truePose(int k) {
  const double t = 0.1 * k;
  return {1.0 + 2.3 * std::cos(t), 0.9 + 1.3 * std::sin(t), t + M_PI / 2.0};
}
/// Odometry with a scale error and a heading drift, from `start` (a session's own frame).
core::Pose2 odometryPose(int k, int first, const core::Pose2& start) {
  core::Pose2 odom = start;
  for (int i = first + 1; i <= k; ++i) {
    core::Pose2 inc = core::Pose2::between(truePose(i - 1), truePose(i));
    inc.x *= 1.05;
    inc.yaw += 0.01;
    odom = odom * inc;
  }
  return odom;
}

std::string param(const std::string& name) {
  std::string v;
  ros::param::get("~" + name, v);
  return v;
}

class Continue : public ::testing::Test {
 protected:
  void SetUp() override {
    ::mkdir(dir_.c_str(), 0755);
    scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("scan", 10);
    pose_sub_ = nh_.subscribe("pose", 200, &Continue::onPose, this);
    map_points_sub_ = nh_.subscribe("map_points", 1, &Continue::onMapPoints, this);
    trajectory_sub_ = nh_.subscribe("trajectory", 1, &Continue::onTrajectory, this);
    room::sendLaserMounting(static_broadcaster_, kLaserInBase);
  }
  void TearDown() override { unloadSlam(); }

  /// Loads /slam (sparse_nav/Slam) with `params` (the rest: the code's defaults).
  bool loadSlam(const std::map<std::string, XmlRpc::XmlRpcValue>& params) {
    ros::param::del("/slam");
    ros::param::set("/slam/map_publish_period", 0.2);
    for (const auto& [name, value] : params) ros::param::set("/slam/" + name, value);
    nodelet::NodeletLoad load;
    load.request.name = "/slam";
    load.request.type = "sparse_nav/Slam";
    if (!ros::service::waitForService("/manager/load_nodelet", ros::Duration(20.0)) ||
        !ros::service::call("/manager/load_nodelet", load) || !load.response.success)
      return false;
    loaded_ = true;
    return ros::service::waitForService("/slam/save_map", ros::Duration(20.0));
  }
  /// Unloads /slam: its destructor runs (the save on shutdown) before the call returns.
  bool unloadSlam() {
    if (!loaded_) return true;
    loaded_ = false;
    nodelet::NodeletUnload unload;
    unload.request.name = "/slam";
    return ros::service::call("/manager/unload_nodelet", unload) && unload.response.success;
  }

  /// Scan k with odometry `odometry`; waits for its pose (false: none within 10 s).
  bool step(int k, const core::Pose2& odometry) {
    const ros::Time stamp = room::nextStamp(last_sent_);
    k_of_[stamp] = k;
    room::sendOdometry(tf_broadcaster_, odometry, stamp);
    scan_pub_.publish(room::simulateScan(truePose(k) * kLaserInBase, "laser", stamp, -M_PI,
                                         2.0 * M_PI / 180, 180));
    const bool ok = waiter_.waitFor([&] { return poses_.count(stamp) > 0; }, 10.0);
    if (ok) {
      std::lock_guard<std::mutex> lock(waiter_.mutex());
      const core::Pose2& p = poses_.at(stamp);
      worst_ = std::max(worst_, std::hypot(p.x - truePose(k).x, p.y - truePose(k).y));
    }
    return ok;
  }

  /// The first scan of a session, repeated until the new Slam's subscriptions (tf, points) are
  /// up and it answers; returns the poses received in the session so far (each one a
  /// recorded scan).
  long connect(int k, const core::Pose2& odometry) {
    const std::size_t before = posesReceived();
    for (int attempt = 0; attempt < 100; ++attempt) {
      const ros::Time stamp = room::nextStamp(last_sent_);
      k_of_[stamp] = k;
      room::sendOdometry(tf_broadcaster_, odometry, stamp);
      scan_pub_.publish(room::simulateScan(truePose(k) * kLaserInBase, "laser", stamp, -M_PI,
                                           2.0 * M_PI / 180, 180));
      if (waiter_.waitFor([&] { return poses_.count(stamp) > 0; }, 0.3)) break;
    }
    return static_cast<long>(posesReceived() - before);
  }
  std::size_t posesReceived() {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    return poses_.size();
  }

  template <typename Srv>
  Srv call(const std::string& service, const std::string& path = "") {
    Srv srv;
    if constexpr (!std::is_same_v<Srv, std_srvs::Trigger>) srv.request.path = path;
    EXPECT_TRUE(ros::service::call(service, srv)) << service;
    return srv;
  }

  /// The file's recorded scan count, or -1 while it cannot be read (not yet written).
  static long scansIn(const std::string& path) {
    try {
      return static_cast<long>(io::loadMapFile(path).scans.size());
    } catch (const core::InputError&) {
      return -1;
    }
  }

  void onPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    poses_[msg->header.stamp] = conv::fromPoseMsg(msg->pose.pose);
    waiter_.notify();
  }
  void onMapPoints(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    map_points_ = static_cast<long>(msg->width) * msg->height;
    waiter_.notify();
  }
  void onTrajectory(const nav_msgs::Path::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    trajectory_ = static_cast<long>(msg->poses.size());
    waiter_.notify();
  }

  ros::NodeHandle nh_;
  const std::string dir_ = param("dir");
  room::Waiter waiter_;
  std::map<ros::Time, core::Pose2> poses_;
  std::map<ros::Time, int> k_of_;  ///< the loop index of every scan sent
  long map_points_ = -1, trajectory_ = -1;
  double worst_ = 0.0;
  bool loaded_ = false;
  ros::Time last_sent_;
  ros::Publisher scan_pub_;
  ros::Subscriber pose_sub_, map_points_sub_, trajectory_sub_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;
};

TEST_F(Continue, AVersion1MapFileStillLoads) {
  const std::string fixture = param("fixture");
  ASSERT_EQ(io::loadMapFile(fixture).version, 1u);
  ASSERT_TRUE(loadSlam({{"mode", "mapping"}, {"map_file", fixture}}));
  EXPECT_TRUE(waiter_.waitFor([&] { return map_points_ == 260; }, 10.0)) << map_points_;
  const auto optimize = call<std_srvs::Trigger>("/slam/optimize");
  EXPECT_FALSE(optimize.response.success);
  EXPECT_NE(optimize.response.message.find("without a record of scans"), std::string::npos)
      << optimize.response.message;
  const std::string resaved = dir_ + "/v1_resaved.snavmap";
  EXPECT_TRUE(call<SaveMap>("/slam/save_map", resaved).response.success);
  const io::MapFile again = io::loadMapFile(resaved);
  EXPECT_EQ(again.version, 2u);
  EXPECT_EQ(again.map.points.size(), 260u);
  EXPECT_TRUE(again.scans.empty());  // nothing recorded: the loaded map's scans are unknown
  EXPECT_TRUE(unloadSlam());
}

TEST_F(Continue, AutosaveShutdownSaveAndASecondSession) {
  const std::string first = dir_ + "/session1.snavmap", second = dir_ + "/session2.snavmap";
  const int n1 = 45, n2 = 55;
  // Session 1, with the autosave.
  // The map frame is the room's: session 1 starts at the true start pose.
  XmlRpc::XmlRpcValue start;
  start.setSize(3);
  start[0] = truePose(0).x;
  start[1] = truePose(0).y;
  start[2] = truePose(0).yaw;
  ASSERT_TRUE(loadSlam({{"mode", "mapping"},
                        {"map_file_out", first},
                        {"autosave_period", 0.5},
                        {"initial_pose", start}}));
  const std::size_t before = posesReceived();
  ASSERT_GT(connect(0, core::Pose2()), 0) << "no pose for the first scans";
  for (int k = 1; k < n1; ++k) ASSERT_TRUE(step(k, odometryPose(k, 0, core::Pose2())));
  EXPECT_LT(worst_, 0.1);
  // Within a period or two of the last scan, the autosave holds every scan: at least the ones
  // whose pose came, at most the ones sent (the pose of a connect attempt may have gone out
  // before this test's subscription to the new Slam was up).
  const long received = static_cast<long>(posesReceived() - before);
  const long sent1 = static_cast<long>(k_of_.size());
  EXPECT_GE(received, n1);
  ros::WallDuration(1.5).sleep();  // three autosave periods
  const long recorded = scansIn(first);
  EXPECT_GE(recorded, received);
  EXPECT_LE(recorded, sent1);
  std::remove(first.c_str());
  EXPECT_TRUE(unloadSlam());  // the save on shutdown writes it again
  EXPECT_EQ(scansIn(first), recorded);

  // Session 2: the map of session 1, an odometry in a frame of its own.
  worst_ = 0.0;
  ASSERT_TRUE(loadSlam({{"mode", "mapping"}, {"map_file", first}, {"map_file_out", second}}));
  const core::Pose2 other_frame(-7.0, 3.0, 1.2);
  const long first2 = connect(n1, other_frame);
  ASSERT_GT(first2, 0) << "no pose for the first scans of session 2";
  for (int k = n1 + 1; k < n1 + n2; ++k) ASSERT_TRUE(step(k, odometryPose(k, n1, other_frame)));
  EXPECT_LT(worst_, 0.1) << "session 2 tracks in session 1's map frame";
  {
    std::lock_guard<std::mutex> lock(waiter_.mutex());
    trajectory_ = -1;
  }
  const auto optimize = call<std_srvs::Trigger>("/slam/optimize");
  EXPECT_TRUE(optimize.response.success) << optimize.response.message;
  // "N scans, ...": every scan of both sessions, as above at least those whose pose came.
  const long total = std::atol(optimize.response.message.c_str());
  EXPECT_GE(total, recorded + n2) << optimize.response.message;
  EXPECT_LE(total, static_cast<long>(k_of_.size())) << optimize.response.message;
  EXPECT_TRUE(waiter_.waitFor([&] { return trajectory_ == total; }, 10.0)) << trajectory_;
  EXPECT_TRUE(call<SaveMap>("/slam/save_map").response.success);  // "" = map_file_out
  const io::MapFile saved = io::loadMapFile(second);
  ASSERT_EQ(saved.scans.size(), static_cast<std::size_t>(total));
  const auto restart = static_cast<std::size_t>(recorded);  // session 2's first scan
  EXPECT_FALSE(saved.scans[restart - 1].batch.odometry_restart);
  EXPECT_TRUE(saved.scans[restart].batch.odometry_restart);
  for (std::size_t k = restart + 1; k < saved.scans.size(); ++k)
    EXPECT_FALSE(saved.scans[k].batch.odometry_restart) << k;
  ASSERT_TRUE(saved.robot_pose);
  const core::Pose2 last = truePose(n1 + n2 - 1);
  EXPECT_LT(std::hypot(saved.robot_pose->x - last.x, saved.robot_pose->y - last.y), 0.1);
  // The optimised poses of both sessions stay on the truth.
  double worst = 0.0;
  for (const core::RecordedScan& scan : saved.scans) {
    const auto it = k_of_.lower_bound(ros::Time(scan.stamp - 1e-6));
    ASSERT_NE(it, k_of_.end());
    const core::Pose2 t = truePose(it->second);
    worst = std::max(worst, std::hypot(scan.batch.pose.x - t.x, scan.batch.pose.y - t.y));
  }
  EXPECT_LT(worst, 0.1);
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  return sparse_nav::room::runRosTests(argc, argv, "slam_continue_test");
}
