// The Simulator's ~lockstep (see simulator_lockstep.test: speedup 10, lockstep_timeout 1 s):
// this test plays the Slam, answering scans on `pose` with the scan's stamp. Answered late, the
// clock waits at each scan (it shows the scan's stamp until the answer) and runs far slower than
// speedup; not answered, it waits the timeout once and then runs free at speedup.
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/LaserScan.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <thread>

#include "lockstep_slam_stub.hpp"

namespace sparse_nav {
namespace {

using Clock = std::chrono::steady_clock;

using namespace lockstep_stub;  // NOLINT(google-build-using-namespace): the tests' own helpers

/// Waits (wall) for a scan newer than `after`; returns its stamp, or zero on timeout.
ros::Time nextScan(const ros::Time& after, double seconds) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (ros::ok() && Clock::now() < deadline) {
    const ros::Time s = lastScan();
    if (s > after) return s;
    sleepWall(0.002);
  }
  return ros::Time();
}

TEST(SimulatorLockstep, TheClockWaitsAtEachScanForItsPose) {
  ASSERT_FALSE(nextScan(ros::Time(), 20.0).isZero()) << "no scans";
  // Before this node connected the clock timed out and ran free: answering brings the lockstep
  // back, and the clock then stops at the next scan (the first one left unanswered).
  ros::Time scan;
  for (int tries = 0; tries < 50 && scan.isZero(); ++tries) {
    answer(lastScan());
    sleepWall(0.2);
    const ros::Time waiting = lastScan();
    sleepWall(0.2);
    if (lastScan() == waiting && clockNow() == waiting) scan = waiting;
  }
  ASSERT_FALSE(scan.isZero()) << "the clock never stopped at a scan";
  const ros::Time sim0 = scan;
  const auto wall0 = Clock::now();
  for (int i = 0; i < 5; ++i) {
    sleepWall(0.3);  // a slow estimator: 0.3 wall s per scan
    // Waiting: the clock stands at the scan and no later scan has gone out.
    EXPECT_NEAR((clockNow() - scan).toSec(), 0.0, 1e-6) << "scan " << i;
    EXPECT_EQ(lastScan(), scan);
    answer(scan);
    const ros::Time next = nextScan(scan, 5.0);
    ASSERT_FALSE(next.isZero()) << "the answer did not release the clock";
    EXPECT_NEAR((next - scan).toSec(), 0.1, 1e-6);  // the next scan, none skipped
    scan = next;
  }
  const double sim = (scan - sim0).toSec();
  const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
  std::printf("lockstep: %.2f sim s in %.2f wall s answering after 0.3 s\n", sim, wall);
  EXPECT_LT(sim / wall, 1.0);  // speedup 10 asked: the answers set the pace
  answer(scan);
}

TEST(SimulatorLockstep, WithoutAnswersItWaitsTheTimeoutThenRunsFree) {
  sleepWall(0.4);  // the scan after the last answer went out and waits
  const ros::Time scan = lastScan();
  EXPECT_EQ(clockNow(), scan) << "the clock did not wait at the unanswered scan";
  sleepWall(0.4);  // still within the 1 s timeout
  EXPECT_EQ(lastScan(), scan) << "the clock went on before the timeout";
  sleepWall(1.2);  // past it: free, at speedup 10
  const ros::Time t0 = clockNow();
  const auto w0 = Clock::now();
  sleepWall(2.0);
  const double sim = (clockNow() - t0).toSec();
  const double wall = std::chrono::duration<double>(Clock::now() - w0).count();
  std::printf("lockstep timed out: %.2f sim s in %.2f wall s\n", sim, wall);
  EXPECT_GT(sim / wall, 2.0);  // as simulator_test's free clock: generous for a loaded machine
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "simulator_lockstep_test");
  ros::NodeHandle nh;
  sparse_nav::lockstep_stub::Observed observed;
  sparse_nav::lockstep_stub::g = &observed;
  ros::Publisher pose = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("pose", 10);
  sparse_nav::lockstep_stub::g_pose = &pose;
  ros::Subscriber scan_sub = nh.subscribe<sensor_msgs::LaserScan>(
      "scan", 10, [&](const sensor_msgs::LaserScan::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(observed.mutex);
        observed.last_scan = m->header.stamp;
        ++observed.scans;
      });
  ros::Subscriber clock_sub = nh.subscribe<rosgraph_msgs::Clock>(
      "/clock", 100, [&](const rosgraph_msgs::Clock::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(observed.mutex);
        observed.clock = m->clock;
      });
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (pose.getNumSubscribers() == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}
