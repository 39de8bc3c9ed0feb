// Fault injection on the whole stack (fault_injection.test: Simulator + LaserBridge + Slam
// localizing on the demo flat + Planner + Controller in one manager). The test relays the
// Simulator's laser (sim_scan) to `scan` and turns the robot on the spot (cmd_vel) so that
// tracking has something to do. Per fault: the stack survives (the manager and the nodes'
// services answer), the Slam's pose comes back and matches the ground truth again once the fault
// ends; at the end no callback anywhere threw (every ~callback_exceptions is 0). Faults, in the
// issue's priority order: LaserScans with inconsistent sizes, all-NaN, all-max-range; a NaN
// initialpose; the clock jumping back and forward; the laser silent for 3 s; a 2 s gap in the
// odometry (tf odom -> base_link) and a 0.5 m odometry jump (the Simulator's test-only
// ~fault/* topics, ~fault_injection); scans at 10x the rate for 10 s; 100 goals a second for
// 5 s, then a normal goal is reached. (~save_map and the Planner's map faults:
// fault_injection_io.test.)
#include <actionlib/client/simple_action_client.h>
#include <actionlib_msgs/GoalStatus.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/Point.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/UInt64.h>
#include <tf2/exceptions.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <atomic>
#include <cmath>
#include <iostream>
#include <iterator>
#include <limits>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "callback_exceptions.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/time_math.hpp"
#include "stack_watch.hpp"
#include "wait_for.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;
using test::StackWatch;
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
    odom_gap_pub_ = nh.advertise<std_msgs::Float64>("simulator/fault/odom_gap", 1);
    odom_jump_pub_ = nh.advertise<geometry_msgs::Point>("simulator/fault/odom_jump", 1);
    scan_burst_pub_ = nh.advertise<std_msgs::Float64MultiArray>("simulator/fault/scan_burst", 1);
    goal_pub_ = nh.advertise<geometry_msgs::PoseStamped>("move_base_simple/goal", 100);
    tf_buffer_ = new tf2_ros::Buffer;
    tf_listener_ = new tf2_ros::TransformListener(*tf_buffer_);
    subs_.push_back(nh.subscribe("plan", 100, &FaultInjection::onPlan));
    subs_.push_back(nh.subscribe("sim_scan", 10, &FaultInjection::onScan));
    watch_.start(nh);
    subs_.push_back(nh.subscribe("/rosout", 1000, &FaultInjection::onLog));
    subs_.push_back(nh.subscribe("/diagnostics", 100, &FaultInjection::onDiagnostics));
    exception_watch_.watch(nh, {std::begin(kNodes), std::end(kNodes)});
    // Turn on the spot at the front door, 0.3 rad/s: 20 Hz wall is every 0.25 sim s at speedup
    // 5, inside the Simulator's 0.5 sim s cmd_timeout.
    drive_timer_ = nh.createWallTimer(ros::WallDuration(0.05), [](const ros::WallTimerEvent&) {
      if (!driving_) return;  // the Controller drives (the goal tests)
      geometry_msgs::Twist cmd;
      cmd.angular.z = 0.3;
      cmd_pub_.publish(cmd);
    });
    ASSERT_TRUE(waitFor([] { return watch_.poses() >= 20; }, 90.0)) << "the Slam never localized";
  }
  static void TearDownTestSuite() {
    // Every static ROS handle is released here, while roscpp is alive: destroyed at exit, after
    // roscpp's own statics, they would unsubscribe from a freed TopicManager (a heap use after
    // free that ASan reported, scripts/sanitize.sh).
    drive_timer_ = ros::WallTimer();
    watch_.shutdown();
    exception_watch_.shutdown();
    subs_.clear();
    for (ros::Publisher* p : {&scan_pub_, &cmd_pub_, &initial_pose_pub_, &clock_pub_,
                              &odom_gap_pub_, &odom_jump_pub_, &scan_burst_pub_, &goal_pub_})
      *p = ros::Publisher();
    delete tf_listener_;
    delete tf_buffer_;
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
  static void onPlan(const nav_msgs::Path::ConstPtr&) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++plans_;
  }
  static std::size_t plans() {
    std::lock_guard<std::mutex> lock(mutex_);
    return plans_;
  }
  static std::size_t scansSeen() {
    std::lock_guard<std::mutex> lock(mutex_);
    return scans_seen_;
  }
  /// tf map -> odom (the Slam's correction of the odometry), latest.
  static bool mapToOdom(core::Pose2& out) {
    try {
      out = conv::fromTransformMsg(
          tf_buffer_->lookupTransform("map", "odom", ros::Time(0)).transform);
      return true;
    } catch (const tf2::TransformException&) {
      return false;
    }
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
  static void setFault(Fault f) {
    std::lock_guard<std::mutex> lock(mutex_);
    fault_ = f;
  }
  /// Waits `seconds` of sim time (at most `wall` s of wall time).
  static bool sleepSim(double seconds, double wall = 30.0) {
    const ros::Time until = ros_time::addClamped(ros::Time::now(), seconds);
    return waitFor([&] { return ros::Time::now() >= until; }, wall);
  }
  /// The manager and the nodes still answer.
  static void expectAlive(const std::string& after) {
    for (const char* service :
         {"/sparse_nav_manager/list", "/slam/save_map", "/make_plan", "/planner/go_to_place"})
      EXPECT_TRUE(ros::service::exists(service, false)) << service << " gone after " << after;
  }
  /// After a fault: `n` new Slam poses within 30 s wall, the last within 0.2 m / 0.2 rad of the
  /// ground truth (the robot keeps turning).
  /// The Slam's /diagnostics status ("slam: SLAM state"), every one since the last take.
  static void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& status : msg->status)
      if (status.name == "slam: SLAM state")
        slam_status_.emplace_back(status.level, status.message);
  }
  static std::vector<std::pair<int, std::string>> takeSlamStatus() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::pair<int, std::string>> out;
    out.swap(slam_status_);
    return out;
  }
  /// Waits for a Slam status of `level` whose message contains `text`; false after timeout s.
  static bool waitForSlamStatus(int level, const std::string& text, double timeout,
                                std::string* seen = nullptr) {
    return waitFor(
        [&] {
          for (const auto& [l, m] : takeSlamStatus()) {
            if (seen) *seen += std::to_string(l) + " '" + m + "'; ";
            if (l == level && m.find(text) != std::string::npos) return true;
          }
          return false;
        },
        timeout);
  }

  static void expectRecovered(const std::string& after, std::size_t n = 20) {
    const std::size_t before = watch_.poses();
    EXPECT_TRUE(waitFor([&] { return watch_.poses() >= before + n; }, 30.0))
        << "no Slam poses after " << after << " (" << watch_.poses() - before << " of " << n << ")";
    double dpos = 0.0, dyaw = 0.0;
    ASSERT_TRUE(waitFor([&] { return watch_.poseError(dpos, dyaw); }, 5.0)) << after;
    EXPECT_LT(dpos, 0.2) << "position error after " << after;
    EXPECT_LT(dyaw, 0.2) << "yaw error after " << after;
    expectAlive(after);
  }

  static ros::AsyncSpinner* spinner_;
  static ros::Publisher scan_pub_, cmd_pub_, initial_pose_pub_, clock_pub_;
  static ros::Publisher odom_gap_pub_, odom_jump_pub_, scan_burst_pub_, goal_pub_;
  static tf2_ros::Buffer* tf_buffer_;
  static tf2_ros::TransformListener* tf_listener_;
  static std::atomic<bool> driving_;
  static std::size_t plans_;
  static std::vector<ros::Subscriber> subs_;
  static ros::WallTimer drive_timer_;
  static std::mutex mutex_;
  static Fault fault_;
  static std::size_t scans_seen_, clock_jump_logs_;
  static std::vector<std::pair<int, std::string>> slam_status_;
  static StackWatch watch_;
  static test::CallbackExceptionWatch exception_watch_;
};

ros::AsyncSpinner* FaultInjection::spinner_ = nullptr;
ros::Publisher FaultInjection::scan_pub_, FaultInjection::cmd_pub_,
    FaultInjection::initial_pose_pub_, FaultInjection::clock_pub_;
ros::Publisher FaultInjection::odom_gap_pub_, FaultInjection::odom_jump_pub_,
    FaultInjection::scan_burst_pub_, FaultInjection::goal_pub_;
tf2_ros::Buffer* FaultInjection::tf_buffer_ = nullptr;
tf2_ros::TransformListener* FaultInjection::tf_listener_ = nullptr;
std::atomic<bool> FaultInjection::driving_{true};
std::size_t FaultInjection::plans_ = 0;
std::vector<ros::Subscriber> FaultInjection::subs_;
ros::WallTimer FaultInjection::drive_timer_;
std::mutex FaultInjection::mutex_;
Fault FaultInjection::fault_ = Fault::kNone;
std::vector<std::pair<int, std::string>> FaultInjection::slam_status_;
std::size_t FaultInjection::scans_seen_ = 0, FaultInjection::clock_jump_logs_ = 0;
StackWatch FaultInjection::watch_;
test::CallbackExceptionWatch FaultInjection::exception_watch_;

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
// odometry alone (~0.9 rad), and tracking comes back with the scans. /diagnostics says so: a
// warning "no scan for N s" during the silence (diagnostic_stale_after 2 s), OK after.
TEST_F(FaultInjection, LaserSilentFor3s) {
  std::string seen;
  ASSERT_TRUE(waitForSlamStatus(0, "tracking, localizing", 10.0, &seen))
      << "the Slam's /diagnostics is not OK before the fault: " << seen;
  setFault(Fault::kDrop);
  ros::WallDuration(0.2).sleep();  // scans on their way
  const std::size_t before = watch_.poses();
  takeSlamStatus();
  EXPECT_TRUE(sleepSim(3.0));
  seen.clear();
  EXPECT_TRUE(waitForSlamStatus(1, "no scan for", 0.1, &seen))
      << "no /diagnostics warning during 3 s without scans: " << seen;
  EXPECT_LE(watch_.poses(), before + 1) << "the Slam kept publishing poses without scans";
  setFault(Fault::kNone);
  expectRecovered("3 s without scans");
  seen.clear();
  EXPECT_TRUE(waitForSlamStatus(0, "tracking, localizing", 10.0, &seen))
      << "/diagnostics not OK again after the scans came back: " << seen;
}

// No odometry for 2 s (sim): the Simulator publishes neither odom nor tf odom -> base_link.
// The Slam's clouds wait in its tf filter (tf_queue_size 20 = 2 s of scans): no pose meanwhile
// (the fault is real); when the odometry is back they pass (tf interpolates across the gap) and
// tracking goes on.
TEST_F(FaultInjection, OdomTfGap2s) {
  ASSERT_TRUE(waitFor([] { return odom_gap_pub_.getNumSubscribers() > 0; }, 10.0));
  std_msgs::Float64 gap;
  gap.data = 2.0;
  odom_gap_pub_.publish(gap);
  EXPECT_TRUE(sleepSim(0.3));  // clouds with odometry still on their way
  const std::size_t at_start = watch_.poses();
  EXPECT_TRUE(sleepSim(1.4));
  EXPECT_LE(watch_.poses(), at_start + 1) << "Slam poses during the odometry gap";
  EXPECT_TRUE(sleepSim(0.5));  // past the gap's end
  expectRecovered("a 2 s gap in the odometry (tf odom -> base_link)");
}

// The odometry jumps 0.5 m (a slip, a driver glitch) while the robot turns on the spot: the
// Slam's prior is 0.5 m off; the pose comes back onto the ground truth and the correction map ->
// odom takes the jump (it moves by about 0.5 m: the fault is real and was absorbed).
TEST_F(FaultInjection, OdomJump50cm) {
  ASSERT_TRUE(waitFor([] { return odom_jump_pub_.getNumSubscribers() > 0; }, 10.0));
  core::Pose2 before, after;
  ASSERT_TRUE(mapToOdom(before));
  geometry_msgs::Point jump;
  jump.x = 0.5;
  odom_jump_pub_.publish(jump);
  expectRecovered("a 0.5 m jump of the odometry", 40);
  ASSERT_TRUE(mapToOdom(after));
  EXPECT_NEAR(std::hypot(after.x - before.x, after.y - before.y), 0.5, 0.15)
      << "map -> odom did not take the odometry's jump";
}

// Scans at 10x the rate (100 Hz sim, 500 Hz wall at speedup 5) for 10 s (sim): the relay counts
// them (the fault is real). The Slam registers what it can (its queues drop the rest) and never
// falls behind: right after the burst its newest pose is recent, and tracking goes on.
TEST_F(FaultInjection, ScansAt10xRateFor10s) {
  ASSERT_TRUE(waitFor([] { return scan_burst_pub_.getNumSubscribers() > 0; }, 10.0));
  const std::size_t scans_before = scansSeen(), poses_before = watch_.poses();
  std_msgs::Float64MultiArray burst;
  burst.data = {10.0, 10.0};
  scan_burst_pub_.publish(burst);
  EXPECT_TRUE(sleepSim(10.0, 120.0));
  const std::size_t scans = scansSeen() - scans_before, registered = watch_.poses() - poses_before;
  std::cout << "10x burst: " << scans << " scans relayed, " << registered << " Slam poses\n";
  EXPECT_GT(scans, 500u) << "not 10x the rate (10 s at 100 Hz is 1000 scans)";
  EXPECT_GT(registered, 50u) << "the Slam stopped registering during the burst";
  EXPECT_TRUE(sleepSim(0.5));
  double lag = 1e9;
  EXPECT_TRUE(waitFor(
      [&] {
        lag = ros_time::secondsBetween(watch_.lastPoseStamp(), ros::Time::now());
        return lag < 1.0;
      },
      5.0))
      << "the Slam is " << lag << " s behind the clock after the burst (a backlog)";
  expectRecovered("10 s of scans at 10x the rate");
}

// 100 goals a second for 5 s (wall): move_base_simple/goal (the Planner plans each one it takes
// and publishes it, the Controller follows the newest) alternating with move_base action goals
// (each preempts the one before). Nothing crashes, the Planner planned many of them (the flood
// arrived), and then a normal action goal is accepted, driven and reached without a collision.
TEST_F(FaultInjection, GoalFloodThenAGoalIsReached) {
  using Client = actionlib::SimpleActionClient<move_base_msgs::MoveBaseAction>;
  driving_ = false;  // the Controller drives from now on
  Client client("move_base", true);
  ASSERT_TRUE(client.waitForServer(ros::Duration(30.0)));
  ASSERT_TRUE(waitFor([] { return goal_pub_.getNumSubscribers() > 0; }, 10.0));
  const auto goalAt = [](const core::Pose2& p) {
    geometry_msgs::PoseStamped g;
    g.header.frame_id = "map";
    g.header.stamp = ros::Time::now();
    g.pose = conv::toPoseMsg(p);
    return g;
  };
  const std::uint32_t collisions_before = watch_.collisions();
  const core::Pose2 targets[] = {
      {5.0, 0.8, 0.0}, {3.5, 3.0, 1.57}, {1.5, 0.8, 3.14}, {2.5, 0.8, 0.0}};  // the flat's places
  const std::size_t plans_before = plans();
  std::size_t sent = 0;
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(5.0);
  ros::WallRate rate(100.0);
  for (std::size_t i = 0; ros::WallTime::now() < end; ++i, ++sent) {
    const geometry_msgs::PoseStamped goal = goalAt(targets[i % 4]);
    if (i % 2 == 0) {
      goal_pub_.publish(goal);
    } else {
      move_base_msgs::MoveBaseGoal action_goal;
      action_goal.target_pose = goal;
      client.sendGoal(action_goal);
    }
    rate.sleep();
  }
  EXPECT_GE(sent, 400u) << "the flood was slower than 80 goals a second";
  EXPECT_TRUE(waitFor([&] { return plans() >= plans_before + 20; }, 10.0))
      << "the Planner planned " << plans() - plans_before << " of " << sent / 2 << " topic goals";
  expectAlive("100 goals a second for 5 s");

  const core::Pose2 target(2.5, 0.8, 0.0);
  move_base_msgs::MoveBaseGoal goal;
  goal.target_pose = goalAt(target);
  client.sendGoal(goal);
  ASSERT_TRUE(client.waitForResult(ros::Duration(90.0))) << "the goal after the flood never ended";
  EXPECT_EQ(client.getState(), actionlib::SimpleClientGoalState::SUCCEEDED)
      << client.getState().toString() << ": " << client.getState().getText();
  ros::WallDuration(0.3).sleep();  // the newest ground truth
  const core::Pose2 at = watch_.truth();
  EXPECT_LT(std::hypot(at.x - target.x, at.y - target.y), 0.2) << "at " << at.x << ", " << at.y;
  EXPECT_EQ(watch_.collisions(), collisions_before) << "collisions during the goal flood";
}

TEST_F(FaultInjection, NoCallbackThrew) { EXPECT_EQ(exception_watch_.problems(), ""); }

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "fault_injection_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
