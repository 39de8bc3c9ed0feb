#pragma once
// What the Simulator's lockstep rostests (simulator_lockstep_test, simulator_lockstep_lag_test)
// share: they play the Slam, watching `scan` and /clock and answering on `pose` with a scan's
// stamp. The test's main() sets g and g_pose and fills g from its subscribers.
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <ros/ros.h>

#include <chrono>
#include <mutex>
#include <thread>

namespace sparse_nav::lockstep_stub {

struct Observed {
  std::mutex mutex;
  ros::Time clock, last_scan;
  int scans = 0;
  bool answer_at_once = false;  ///< the scan subscriber answers each scan itself
};

inline Observed* g = nullptr;
inline ros::Publisher* g_pose = nullptr;

inline ros::Time lastScan() {
  std::lock_guard<std::mutex> lock(g->mutex);
  return g->last_scan;
}
inline ros::Time clockNow() {
  std::lock_guard<std::mutex> lock(g->mutex);
  return g->clock;
}
inline void sleepWall(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

/// The Slam's estimate for the scan stamped `stamp`.
inline void answer(const ros::Time& stamp) {
  geometry_msgs::PoseWithCovarianceStamped p;
  p.header.stamp = stamp;
  p.header.frame_id = "map";
  p.pose.pose.orientation.w = 1.0;
  g_pose->publish(p);
}

}  // namespace sparse_nav::lockstep_stub
