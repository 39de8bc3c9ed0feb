// The Simulator's ~lockstep_lag 1 (see simulator_lockstep_lag.test: speedup 10, step 0.01 s,
// scans at 10 Hz, lockstep_timeout 1 s): this test plays the Slam. Unanswered, a scan lets the
// clock run on to the step before the next scan and no further; answered, the next scan goes out
// and the clock stops before the one after it. Answered at once, the clock never waits.
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/LaserScan.h>

#include <chrono>
#include <cstdio>
#include <mutex>
#include <thread>

#include "lockstep_slam_stub.hpp"

namespace sparse_nav {
namespace {

using Clock = std::chrono::steady_clock;

using namespace lockstep_stub;  // NOLINT(google-build-using-namespace): the tests' own helpers

/// The scan the clock stands still after (lag 1: one step before the next scan is due), found
/// by answering the latest scan until the clock and the scans stop moving; zero if never.
ros::Time stoppedAfterScan() {
  for (int tries = 0; tries < 50; ++tries) {
    answer(lastScan());
    sleepWall(0.2);
    const ros::Time scan = lastScan(), clock = clockNow();
    sleepWall(0.2);
    if (lastScan() == scan && clockNow() == clock && !scan.isZero()) return scan;
  }
  return ros::Time();
}

TEST(SimulatorLockstepLag, TheClockRunsOnToTheNextScanAndWaitsThereForTheLastOnesPose) {
  ros::Time scan = stoppedAfterScan();
  ASSERT_FALSE(scan.isZero()) << "the clock never stopped";
  for (int i = 0; i < 5; ++i) {
    // Waiting: the clock stands one step short of the next scan (not at the scan itself, as with
    // lag 0), and no later scan has gone out.
    EXPECT_NEAR((clockNow() - scan).toSec(), 0.09, 1e-6) << "scan " << i;
    sleepWall(0.3);
    EXPECT_EQ(lastScan(), scan) << "a scan went out while the last one was unanswered";
    answer(scan);
    sleepWall(0.3);
    const ros::Time next = lastScan();
    EXPECT_NEAR((next - scan).toSec(), 0.1, 1e-6)
        << "the answer released more or less than one scan";
    scan = next;
  }
}

TEST(SimulatorLockstepLag, AnsweredAtOnceTheClockKeepsItsSpeedup) {
  {
    std::lock_guard<std::mutex> lock(g->mutex);
    g->answer_at_once = true;
  }
  answer(lastScan());
  sleepWall(0.5);
  const ros::Time t0 = clockNow();
  const auto w0 = Clock::now();
  sleepWall(2.0);
  const double sim = (clockNow() - t0).toSec();
  const double wall = std::chrono::duration<double>(Clock::now() - w0).count();
  std::printf("lockstep lag 1, answered at once: %.2f sim s in %.2f wall s\n", sim, wall);
  EXPECT_GT(sim / wall, 5.0);  // speedup 10 asked; generous for a loaded machine
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "simulator_lockstep_lag_test");
  ros::NodeHandle nh;
  sparse_nav::lockstep_stub::Observed observed;
  sparse_nav::lockstep_stub::g = &observed;
  ros::Publisher pose = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("pose", 10);
  sparse_nav::lockstep_stub::g_pose = &pose;
  ros::Subscriber scan_sub = nh.subscribe<sensor_msgs::LaserScan>(
      "scan", 10, [&](const sensor_msgs::LaserScan::ConstPtr& m) {
        bool at_once = false;
        {
          std::lock_guard<std::mutex> lock(observed.mutex);
          observed.last_scan = m->header.stamp;
          at_once = observed.answer_at_once;
        }
        if (at_once) sparse_nav::lockstep_stub::answer(m->header.stamp);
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
