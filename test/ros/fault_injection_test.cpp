// Fault injection on the whole stack (fault_injection.test: Simulator + LaserBridge + Slam
// localizing on the demo flat + Planner + Controller in one manager). The test relays the
// Simulator's laser (sim_scan) to `scan` and turns the robot on the spot (cmd_vel) so that
// tracking has something to do. Per fault: the stack survives (the manager and the nodes'
// services answer), the Slam's pose comes back and matches the ground truth again once the fault
// ends; at the end no callback anywhere threw (every ~callback_exceptions is 0). Faults, in the
// issue's priority order: LaserScans with inconsistent sizes, all-NaN, all-max-range; a NaN
// initialpose; the clock jumping back and forward; the laser silent for 3 s.
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/UInt64.h>

#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/time_math.hpp"
#include "wait_for.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;
using test::waitFor;

enum class Fault { kNone, kDrop, kInconsistent, kAllNaN, kAllMaxRange };

const char* const kNodes[] = {"laser_bridge", "slam", "planner", "controller", "simulator"};

class FaultInjection : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    spinner_ = new ros::AsyncSpinner(2);
    spinner_->start();
    ros::NodeHandle nh;
    scan_pub_ = nh.advertise<sensor_msgs::LaserScan>("scan", 10);
    cmd_pub_ = nh.advertise<geometry_msgs::Twist>("cmd_vel", 1);
    initial_pose_pub_ = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("initialpose", 1);
    clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 1);
    subs_.push_back(nh.subscribe("sim_scan", 10, &FaultInjection::onScan));
    subs_.push_back(nh.subscribe("ground_truth", 100, &FaultInjection::onTruth));
    subs_.push_back(nh.subscribe("pose", 100, &FaultInjection::onPose));
    subs_.push_back(nh.subscribe("/rosout", 1000, &FaultInjection::onLog));
    for (const char* node : kNodes)
      subs_.push_back(
          nh.subscribe<std_msgs::UInt64>(std::string("/") + node + "/callback_exceptions", 1,
                                         [node](const std_msgs::UInt64::ConstPtr& m) {
                                           std::lock_guard<std::mutex> lock(mutex_);
                                           exceptions_[node] = m->data;
                                         }));
    // Turn on the spot at the front door, 0.3 rad/s: 20 Hz wall is every 0.25 sim s at speedup
    // 5, inside the Simulator's 0.5 sim s cmd_timeout.
    drive_timer_ = nh.createWallTimer(ros::WallDuration(0.05), [](const ros::WallTimerEvent&) {
      geometry_msgs::Twist cmd;
      cmd.angular.z = 0.3;
      cmd_pub_.publish(cmd);
    });
    ASSERT_TRUE(waitFor([] { return poses() >= 20; }, 90.0)) << "the Slam never localized";
  }
  static void TearDownTestSuite() {
    drive_timer_.stop();
    spinner_->stop();
    delete spinner_;
  }

  static void onScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
    Fault fault;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      fault = fault_;
      ++scans_seen_;
    }
    if (fault == Fault::kDrop) return;
    sensor_msgs::LaserScan::Ptr out(new sensor_msgs::LaserScan(*msg));
    if (fault == Fault::kInconsistent) out->ranges.resize(out->ranges.size() / 2);  // angles kept
    if (fault == Fault::kAllNaN)
      std::fill(out->ranges.begin(), out->ranges.end(), std::numeric_limits<float>::quiet_NaN());
    if (fault == Fault::kAllMaxRange)
      std::fill(out->ranges.begin(), out->ranges.end(), out->range_max);
    scan_pub_.publish(out);
  }
  static void onTruth(const nav_msgs::Odometry::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    truth_[m->header.stamp] = conv::fromPoseMsg(m->pose.pose);
    while (truth_.size() > 5000) truth_.erase(truth_.begin());
  }
  static void onPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++poses_;
    last_pose_ = conv::fromPoseMsg(m->pose.pose);
    last_pose_stamp_ = m->header.stamp;
  }

  static void onLog(const rosgraph_msgs::Log::ConstPtr& m) {
    if (m->msg.find("jump back in time") == std::string::npos) return;
    std::lock_guard<std::mutex> lock(mutex_);
    ++clock_jump_logs_;
  }
  static std::size_t clockJumpLogs() {
    std::lock_guard<std::mutex> lock(mutex_);
    return clock_jump_logs_;
  }
  static std::size_t poses() {
    std::lock_guard<std::mutex> lock(mutex_);
    return poses_;
  }
  static void setFault(Fault f) {
    std::lock_guard<std::mutex> lock(mutex_);
    fault_ = f;
  }
  /// Waits `seconds` of sim time (at most `wall` s of wall time).
  static bool sleepSim(double seconds, double wall = 30.0) {
    const ros::Time until = ros_time::addClamped(ros::Time::now(), seconds);
    return waitFor([&] { return ros::Time::now() >= until; }, wall);
  }
  /// The last Slam pose against the ground truth at (nearest to) its stamp: position and yaw
  /// error; false when there is no truth near that stamp.
  static bool poseError(double& dpos, double& dyaw) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (truth_.empty() || poses_ == 0) return false;
    auto it = truth_.lower_bound(last_pose_stamp_);
    if (it == truth_.end()) it = std::prev(it);
    if (it != truth_.begin()) {
      const auto before = std::prev(it);
      if (std::abs(ros_time::secondsBetween(before->first, last_pose_stamp_)) <
          std::abs(ros_time::secondsBetween(last_pose_stamp_, it->first)))
        it = before;
    }
    if (std::abs(ros_time::secondsBetween(it->first, last_pose_stamp_)) > 0.05) return false;
    dpos = std::hypot(last_pose_.x - it->second.x, last_pose_.y - it->second.y);
    dyaw = std::abs(core::normalizeAngle(last_pose_.yaw - it->second.yaw));
    return true;
  }
  /// The manager and the nodes still answer.
  static void expectAlive(const std::string& after) {
    for (const char* service :
         {"/sparse_nav_manager/list", "/slam/save_map", "/make_plan", "/planner/go_to_place"})
      EXPECT_TRUE(ros::service::exists(service, false)) << service << " gone after " << after;
  }
  /// After a fault: `n` new Slam poses within 30 s wall, the last within 0.2 m / 0.2 rad of the
  /// ground truth (the robot keeps turning).
  static void expectRecovered(const std::string& after, std::size_t n = 20) {
    const std::size_t before = poses();
    EXPECT_TRUE(waitFor([&] { return poses() >= before + n; }, 30.0))
        << "no Slam poses after " << after << " (" << poses() - before << " of " << n << ")";
    double dpos = 0.0, dyaw = 0.0;
    ASSERT_TRUE(waitFor([&] { return poseError(dpos, dyaw); }, 5.0)) << after;
    EXPECT_LT(dpos, 0.2) << "position error after " << after;
    EXPECT_LT(dyaw, 0.2) << "yaw error after " << after;
    expectAlive(after);
  }

  static ros::AsyncSpinner* spinner_;
  static ros::Publisher scan_pub_, cmd_pub_, initial_pose_pub_, clock_pub_;
  static std::vector<ros::Subscriber> subs_;
  static ros::WallTimer drive_timer_;
  static std::mutex mutex_;
  static Fault fault_;
  static std::size_t scans_seen_, poses_, clock_jump_logs_;
  static core::Pose2 last_pose_;
  static ros::Time last_pose_stamp_;
  static std::map<ros::Time, core::Pose2> truth_;
  static std::map<std::string, std::uint64_t> exceptions_;
};

ros::AsyncSpinner* FaultInjection::spinner_ = nullptr;
ros::Publisher FaultInjection::scan_pub_, FaultInjection::cmd_pub_,
    FaultInjection::initial_pose_pub_, FaultInjection::clock_pub_;
std::vector<ros::Subscriber> FaultInjection::subs_;
ros::WallTimer FaultInjection::drive_timer_;
std::mutex FaultInjection::mutex_;
Fault FaultInjection::fault_ = Fault::kNone;
std::size_t FaultInjection::scans_seen_ = 0, FaultInjection::poses_ = 0,
            FaultInjection::clock_jump_logs_ = 0;
core::Pose2 FaultInjection::last_pose_;
ros::Time FaultInjection::last_pose_stamp_;
std::map<ros::Time, core::Pose2> FaultInjection::truth_;
std::map<std::string, std::uint64_t> FaultInjection::exceptions_;

TEST_F(FaultInjection, TracksBeforeAnyFault) { expectRecovered("start"); }

// LaserBridge drops inconsistent scans (counted); all-NaN and all-max-range scans give empty
// clouds, the Slam then goes on with the odometry prior. The Controller's scan check ignores
// them too. 2 s of each.
TEST_F(FaultInjection, BrokenScans) {
  for (const auto& [fault, name] :
       {std::pair<Fault, const char*>{Fault::kInconsistent, "inconsistent ranges / angles"},
        {Fault::kAllNaN, "all-NaN scans"},
        {Fault::kAllMaxRange, "all-max-range scans"}}) {
    setFault(fault);
    EXPECT_TRUE(sleepSim(2.0)) << name;
    setFault(Fault::kNone);
    expectRecovered(std::string("2 s of ") + name);
  }
}

// The Slam ignores a non-finite initialpose (a warning) and keeps tracking.
TEST_F(FaultInjection, InitialPoseNaN) {
  geometry_msgs::PoseWithCovarianceStamped msg;
  msg.header.frame_id = "map";
  msg.header.stamp = ros::Time::now();
  msg.pose.pose.position.x = std::numeric_limits<double>::quiet_NaN();
  msg.pose.pose.orientation.w = 1.0;
  ASSERT_TRUE(waitFor([] { return initial_pose_pub_.getNumSubscribers() > 0; }, 10.0));
  initial_pose_pub_.publish(msg);
  msg.pose.pose.position.x = 1.0;
  msg.pose.pose.orientation.w = std::numeric_limits<double>::quiet_NaN();
  initial_pose_pub_.publish(msg);
  expectRecovered("a NaN initialpose");
}

// For 1 s (wall) /clock flips, 200 times a second, between 5 s back and 30 s ahead of the
// Simulator's own clock, which keeps publishing in between (to every node: jumps back and
// forward, a restarted bag's clock): tf listeners clear their buffers ("Detected jump back in
// time", counted from /rosout: the fault is real), timers re-arm. The scans' stamps never
// jumped, so the Slam goes on once the clock is steady again.
TEST_F(FaultInjection, ClockJumps) {
  ASSERT_TRUE(waitFor([] { return clock_pub_.getNumSubscribers() > 0; }, 10.0));
  const std::size_t jumps_before = clockJumpLogs();
  for (int i = 0; i < 200; ++i) {
    const ros::Time now = ros::Time::now();
    rosgraph_msgs::Clock clock;
    clock.clock = i % 2 == 0 ? ros_time::subtractClamped(now, 5.0, ros::Time(0, 1))
                             : ros_time::addClamped(now, 30.0);
    clock_pub_.publish(clock);
    ros::WallDuration(0.005).sleep();
  }
  EXPECT_TRUE(waitFor([&] { return clockJumpLogs() > jumps_before; }, 5.0))
      << "no node noticed the clock jumps";
  expectRecovered("the clock jumping back 5 s and forward 30 s, 200 times");
}

// No scan for 3 s (sim): no Slam pose meanwhile (the fault is real), the robot turns on
// odometry alone (~0.9 rad), and tracking comes back with the scans.
TEST_F(FaultInjection, LaserSilentFor3s) {
  setFault(Fault::kDrop);
  ros::WallDuration(0.2).sleep();  // scans on their way
  const std::size_t before = poses();
  EXPECT_TRUE(sleepSim(3.0));
  EXPECT_LE(poses(), before + 1) << "the Slam kept publishing poses without scans";
  setFault(Fault::kNone);
  expectRecovered("3 s without scans");
}

TEST_F(FaultInjection, NoCallbackThrew) {
  ros::WallDuration(0.5).sleep();  // the latched counters
  std::lock_guard<std::mutex> lock(mutex_);
  for (const char* node : kNodes) {
    const auto it = exceptions_.find(node);
    ASSERT_NE(it, exceptions_.end()) << "no ~callback_exceptions from " << node;
    EXPECT_EQ(it->second, 0u) << node << " caught exceptions in its callbacks";
  }
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "fault_injection_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
