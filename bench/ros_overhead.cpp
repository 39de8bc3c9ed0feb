// ROS overhead of the SLAM pipeline: from a LaserScan's publication to the LaserBridge (in the
// same process, intra-process zero-copy) to the reception of the tf map -> odom that the Slam
// nodelet publishes for it, against the core's own Mapper::processScan time on the same scans.
// Both nodelets run in this process (nodelet::Loader, as in a manager); scans are sent in lock
// step (the next one after the tf for the last one arrived), so no queueing is measured.
//
//   Usage: ros_overhead LOG [--scans N]   (needs a ROS master; bench/ros_overhead.sh starts one)
// Prints per-scan medians / p90 of both and their difference.

#include <nodelet/loader.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "sparse_nav/core/slam/mapper.hpp"
#include "sparse_nav/io/log_reader.hpp"
#include "sparse_nav/ros/conversions.hpp"

namespace {

using Clock = std::chrono::steady_clock;
namespace conv = sparse_nav::ros_conversions;
namespace core = sparse_nav::core;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

/// Waits for tf map -> odom with a given stamp (the Slam future-dates it by
/// transform_tolerance, set to 0 here so the stamp is the scan's).
class TfWatcher {
 public:
  explicit TfWatcher(ros::NodeHandle& nh)
      : sub_(nh.subscribe("/tf", 100, &TfWatcher::onTf, this, ros::TransportHints().tcpNoDelay())) {
  }
  void expect(const ros::Time& stamp) {
    std::lock_guard<std::mutex> lock(mutex_);
    expected_ = stamp;
    arrived_.reset();
  }
  std::optional<Clock::time_point> wait(double seconds) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, std::chrono::duration<double>(seconds),
                 [&] { return arrived_.has_value(); });
    return arrived_;
  }

 private:
  void onTf(const tf2_msgs::TFMessage::ConstPtr& msg) {
    const Clock::time_point now = Clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& t : msg->transforms)
      if (t.header.frame_id == "map" && t.child_frame_id == "odom" && t.header.stamp == expected_)
        arrived_ = now;
    if (arrived_) cv_.notify_all();
  }
  std::mutex mutex_;
  std::condition_variable cv_;
  ros::Time expected_;
  std::optional<Clock::time_point> arrived_;
  ros::Subscriber sub_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "ros_overhead", ros::init_options::AnonymousName);
  if (argc < 2) {
    std::fprintf(stderr, "usage: ros_overhead LOG [--scans N]\n");
    return 2;
  }
  std::size_t max_scans = 1000000;
  for (int i = 2; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--scans") max_scans = std::stoul(argv[i + 1]);

  std::vector<sparse_nav::io::LogRecord> records;
  try {
    auto reader = sparse_nav::io::openLog(argv[1]);
    sparse_nav::io::LogRecord r;
    while (records.size() < max_scans && reader->next(r))
      if (r.has_odometry) records.push_back(r);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ros_overhead: %s\n", e.what());
    return 2;
  }
  if (records.empty()) {
    std::fprintf(stderr, "ros_overhead: no scans with odometry in %s\n", argv[1]);
    return 2;
  }
  // One mounting for all scans (a static tf in ROS): the first scan's.
  const core::Pose2 mount = records.front().scan.laser_in_base;
  for (auto& r : records) r.scan.laser_in_base = mount;

  // 1. The core alone.
  std::vector<double> core_ms;
  {
    core::Mapper mapper{core::MapperConfig()};
    for (const auto& r : records) {
      const auto t0 = Clock::now();
      mapper.processScan(r.scan, r.odometry);
      core_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
  }

  // 2. The nodelets, in this process.
  ros::NodeHandle nh;
  ros::param::set("/ros_overhead_slam/transform_tolerance", 0.0);
  ros::param::set("/ros_overhead_slam/map_publish_period", 1.0);
  ros::param::set("/ros_overhead_bridge/tf_timeout", 1.0);
  nodelet::Loader loader(false);
  const nodelet::M_string remap;
  const nodelet::V_string args;
  if (!loader.load("/ros_overhead_bridge", "sparse_nav/LaserBridge", remap, args) ||
      !loader.load("/ros_overhead_slam", "sparse_nav/Slam", remap, args)) {
    std::fprintf(stderr,
                 "ros_overhead: cannot load the nodelets (source build/devel/setup.bash)\n");
    return 2;
  }
  ros::AsyncSpinner spinner(2);
  spinner.start();
  ros::Publisher scan_pub = nh.advertise<sensor_msgs::LaserScan>("scan", 10);
  tf2_ros::StaticTransformBroadcaster static_broadcaster;
  tf2_ros::TransformBroadcaster broadcaster;
  TfWatcher watcher(nh);
  geometry_msgs::TransformStamped laser;
  laser.header.stamp = ros::Time::now();
  laser.header.frame_id = "base_link";
  laser.child_frame_id = "laser";
  laser.transform = conv::toTransformMsg(mount);
  static_broadcaster.sendTransform(laser);

  std::vector<double> ros_ms;
  std::size_t lost = 0;
  const ros::WallTime connect_deadline = ros::WallTime::now() + ros::WallDuration(10.0);
  while (scan_pub.getNumSubscribers() == 0 && ros::WallTime::now() < connect_deadline)
    ros::WallDuration(0.01).sleep();
  for (std::size_t i = 0; i < records.size() && ros::ok(); ++i) {
    const auto& r = records[i];
    const ros::Time stamp = conv::toRosTime(r.scan.stamp);
    geometry_msgs::TransformStamped odom;
    odom.header.stamp = stamp;
    odom.header.frame_id = "odom";
    odom.child_frame_id = "base_link";
    odom.transform = conv::toTransformMsg(r.odometry);
    sensor_msgs::LaserScan::Ptr scan(new sensor_msgs::LaserScan);
    scan->header.stamp = stamp;
    scan->header.frame_id = "laser";
    scan->angle_min = static_cast<float>(r.scan.angle_min);
    scan->angle_increment = static_cast<float>(r.scan.angle_increment);
    scan->angle_max =
        static_cast<float>(r.scan.angle_min + (r.scan.ranges.size() - 1) * r.scan.angle_increment);
    scan->range_min = static_cast<float>(r.scan.range_min);
    scan->range_max = static_cast<float>(r.scan.range_max);
    scan->ranges = r.scan.ranges;
    watcher.expect(stamp);
    broadcaster.sendTransform(odom);  // odometry first, as a driver would have sent it
    const auto t0 = Clock::now();
    scan_pub.publish(scan);
    const auto t1 = watcher.wait(i == 0 ? 10.0 : 5.0);
    if (!t1) {
      ++lost;
      continue;
    }
    ros_ms.push_back(std::chrono::duration<double, std::milli>(*t1 - t0).count());
  }
  spinner.stop();

  const double core_med = percentile(core_ms, 0.5), ros_med = percentile(ros_ms, 0.5);
  std::printf("scans %zu (%zu beams), tf received for %zu, lost %zu\n", records.size(),
              records.front().scan.ranges.size(), ros_ms.size(), lost);
  std::printf("core Mapper::processScan      median %.3f ms  p90 %.3f ms\n", core_med,
              percentile(core_ms, 0.9));
  std::printf("scan -> bridge -> slam -> tf  median %.3f ms  p90 %.3f ms\n", ros_med,
              percentile(ros_ms, 0.9));
  std::printf("overhead (median difference)  %.3f ms\n", ros_med - core_med);
  return lost > records.size() / 10 ? 1 : 0;
}
