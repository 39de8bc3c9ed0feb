// The Simulator nodelet (see simulator.test: the demo flat, hallway start facing +x, speedup 10,
// 270 beams). Every wait is on a condition with a wall-clock deadline. The tests run in order
// on one simulator: scans and clock first, then a forward drive (ground truth, odometry), then
// on into the bathroom wall (collision, no passing through), then NaN and stale commands.
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/UInt32.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <mutex>
#include <thread>

#include "sparse_nav/ros/conversions.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;
using Clock = std::chrono::steady_clock;

constexpr double kWallX = 10.0;  // the outer east wall (through the bathroom door), free side
constexpr double kRobotRadius = 0.2;

struct Observed {
  std::mutex mutex;
  sensor_msgs::LaserScan scan;
  int scans = 0;
  nav_msgs::Odometry odom, truth;
  int odoms = 0, truths = 0;
  double max_truth_x = -1e9;
  bool truth_finite = true;
  std::uint32_t collisions = 0;
  bool have_collisions = false;
  ros::Time clock;
};

Observed* g = nullptr;
ros::Publisher* g_cmd = nullptr;

bool waitFor(const std::function<bool()>& done, double seconds) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (ros::ok() && Clock::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(g->mutex);
      if (done()) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::lock_guard<std::mutex> lock(g->mutex);
  return done();
}

void sendCmd(double v, double w) {
  geometry_msgs::Twist t;
  t.linear.x = v;
  t.angular.z = w;
  g_cmd->publish(t);
}

/// Publishes (v, w) every 10 ms of wall time (0.1 s of sim time at speedup 10) until `done`.
bool driveUntil(double v, double w, const std::function<bool()>& done, double seconds) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (ros::ok() && Clock::now() < deadline) {
    sendCmd(v, w);
    {
      std::lock_guard<std::mutex> lock(g->mutex);
      if (done()) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(Simulator, ScansArriveWithTheConfiguredBeamCount) {
  ASSERT_TRUE(waitFor([] { return g->scans >= 3; }, 20.0)) << "no scans";
  std::lock_guard<std::mutex> lock(g->mutex);
  const sensor_msgs::LaserScan& s = g->scan;
  EXPECT_EQ(s.ranges.size(), 270u);
  EXPECT_EQ(s.header.frame_id, "laser");
  EXPECT_EQ(conv::checkLaserScan(s), "");
  // Facing +x in the hallway at (1.5, 0.8), laser 0.1 m ahead: the beam straight ahead sees
  // the wall at x = 8.4 (6.8 m), within a few noise sigmas.
  const int ahead = static_cast<int>(std::lround(-s.angle_min / s.angle_increment));
  EXPECT_NEAR(s.ranges[ahead], kWallX - 1.6, 0.06);
}

TEST(Simulator, ClockRunsFasterThanWallTime) {
  ASSERT_TRUE(waitFor([] { return !g->clock.isZero(); }, 10.0));
  ros::Time t0;
  {
    std::lock_guard<std::mutex> lock(g->mutex);
    t0 = g->clock;
  }
  const auto w0 = Clock::now();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  std::lock_guard<std::mutex> lock(g->mutex);
  const double sim = (g->clock - t0).toSec();
  const double wall = std::chrono::duration<double>(Clock::now() - w0).count();
  std::printf("simulator: %.2f sim s in %.2f wall s (x%.1f, speedup 10 asked)\n", sim, wall,
              sim / wall);
  // Generous: a loaded CI machine may not reach 10, but sim time must outrun wall time.
  EXPECT_GT(sim / wall, 2.0);
}

TEST(Simulator, ForwardCommandMovesGroundTruthForwardAndOdometryDriftsButStaysClose) {
  ASSERT_TRUE(waitFor([] { return g->truths > 0 && g->odoms > 0; }, 10.0));
  core::Pose2 truth0, odom0;
  {
    std::lock_guard<std::mutex> lock(g->mutex);
    truth0 = conv::fromPoseMsg(g->truth.pose.pose);
    odom0 = conv::fromPoseMsg(g->odom.pose.pose);
  }
  EXPECT_NEAR(truth0.x, 1.5, 1e-6);
  EXPECT_NEAR(truth0.y, 0.8, 1e-6);
  ASSERT_TRUE(driveUntil(
      0.5, 0.0, [&] { return conv::fromPoseMsg(g->truth.pose.pose).x > truth0.x + 2.0; }, 30.0))
      << "ground truth did not move 2 m forward";
  sendCmd(0.0, 0.0);
  // Let the base stop, then compare the motion seen by odometry and by ground truth.
  ASSERT_TRUE(waitFor([] { return std::abs(g->truth.twist.twist.linear.x) < 1e-9; }, 10.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::lock_guard<std::mutex> lock(g->mutex);
  const core::Pose2 truth1 = conv::fromPoseMsg(g->truth.pose.pose);
  const core::Pose2 odom1 = conv::fromPoseMsg(g->odom.pose.pose);
  const core::Pose2 dt = core::Pose2::between(truth0, truth1);
  const core::Pose2 dodom = core::Pose2::between(odom0, odom1);
  EXPECT_GT(dt.x, 2.0);
  EXPECT_NEAR(dt.y, 0.0, 0.02);
  EXPECT_NEAR(dt.yaw, 0.0, 0.02);
  const double drift = std::hypot(dodom.x - dt.x, dodom.y - dt.y);
  std::printf("odometry drift over %.2f m: %.4f m, %.4f rad\n", dt.x, drift,
              std::abs(core::normalizeAngle(dodom.yaw - dt.yaw)));
  EXPECT_GT(drift + std::abs(dodom.yaw - dt.yaw), 1e-6) << "odometry is not noisy";
  EXPECT_LT(drift, 0.2) << "odometry drifts far more than its noise model allows";
}

TEST(Simulator, DrivingIntoAWallCountsACollisionAndDoesNotPassThrough) {
  std::uint32_t before;
  {
    std::lock_guard<std::mutex> lock(g->mutex);
    ASSERT_TRUE(g->have_collisions) << "collisions is latched from the start";
    before = g->collisions;
  }
  EXPECT_EQ(before, 0u);
  ASSERT_TRUE(driveUntil(
      0.6, 0.0, [&] { return g->collisions > before; }, 40.0))
      << "no collision reported";
  // Keep pushing for 3 s of sim time.
  driveUntil(
      0.6, 0.0, [] { return false; }, 0.3);
  sendCmd(0.0, 0.0);
  std::lock_guard<std::mutex> lock(g->mutex);
  EXPECT_GE(g->collisions, 1u);
  EXPECT_LE(g->max_truth_x, kWallX - kRobotRadius + 1e-6) << "the robot went into the wall";
  EXPECT_GT(g->max_truth_x, kWallX - kRobotRadius - 0.05);
}

TEST(Simulator, NonFiniteCommandsAreIgnoredAndStaleCommandsStop) {
  // Back off and turn a bit, then NaN: ignored, the last good command keeps going until stale.
  ASSERT_TRUE(driveUntil(
      -0.3, 0.5, [] { return g->truth.twist.twist.linear.x < -0.2; }, 20.0));
  for (int i = 0; i < 5; ++i) sendCmd(std::numeric_limits<double>::quiet_NaN(), 0.0);
  // No more commands: cmd_timeout (0.5 s sim) later the base ramps to a stop.
  EXPECT_TRUE(waitFor(
      [] {
        return std::abs(g->truth.twist.twist.linear.x) < 1e-9 &&
               std::abs(g->truth.twist.twist.angular.z) < 1e-9;
      },
      10.0));
  std::lock_guard<std::mutex> lock(g->mutex);
  EXPECT_TRUE(g->truth_finite);
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "simulator_test");
  ros::NodeHandle nh;
  sparse_nav::Observed observed;
  sparse_nav::g = &observed;
  ros::Publisher cmd = nh.advertise<geometry_msgs::Twist>("cmd_vel", 10);
  sparse_nav::g_cmd = &cmd;
  auto lock = [&] { return std::lock_guard<std::mutex>(observed.mutex); };
  ros::Subscriber scan_sub = nh.subscribe<sensor_msgs::LaserScan>(
      "scan", 10, [&](const sensor_msgs::LaserScan::ConstPtr& m) {
        auto l = lock();
        observed.scan = *m;
        ++observed.scans;
      });
  ros::Subscriber odom_sub =
      nh.subscribe<nav_msgs::Odometry>("odom", 100, [&](const nav_msgs::Odometry::ConstPtr& m) {
        auto l = lock();
        observed.odom = *m;
        ++observed.odoms;
      });
  ros::Subscriber truth_sub = nh.subscribe<nav_msgs::Odometry>(
      "ground_truth", 100, [&](const nav_msgs::Odometry::ConstPtr& m) {
        auto l = lock();
        observed.truth = *m;
        ++observed.truths;
        const double x = m->pose.pose.position.x;
        if (!std::isfinite(x) || !std::isfinite(m->pose.pose.position.y))
          observed.truth_finite = false;
        observed.max_truth_x = std::max(observed.max_truth_x, x);
      });
  ros::Subscriber collisions_sub =
      nh.subscribe<std_msgs::UInt32>("collisions", 10, [&](const std_msgs::UInt32::ConstPtr& m) {
        auto l = lock();
        observed.collisions = m->data;
        observed.have_collisions = true;
      });
  ros::Subscriber clock_sub = nh.subscribe<rosgraph_msgs::Clock>(
      "/clock", 100, [&](const rosgraph_msgs::Clock::ConstPtr& m) {
        auto l = lock();
        observed.clock = m->clock;
      });
  ros::AsyncSpinner spinner(2);
  spinner.start();
  // The publisher must be connected before the first command matters.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (cmd.getNumSubscribers() == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}
