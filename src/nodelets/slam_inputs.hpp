#pragma once
// The Slam nodelet's two input stages, each a small class (slam.cpp owns and locks them):
//   - TfFilterLedger: the clouds handed to the tf MessageFilter and not yet delivered or
//     dropped, so that a cloud the filter forgot can be rescued;
//   - LaserGroup: with several lasers, the clouds of one instant (one per laser viewpoint,
//     within merge_window of the first) registered together.

#include <ros/time.h>
#include <sensor_msgs/PointCloud2.h>

#include <cstddef>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/slam/mapper.hpp"

namespace sparse_nav {

/// One cloud, parsed, with the odometry at its stamp.
struct SlamCloud {
  ros::Time stamp;
  core::SensorPoints sensor;
  bool has_viewpoint = false;
  std::optional<core::Pose2> odometry;
};

/// ROS 1's MessageFilter::add registers the tf request before it queues the message, so a tf
/// arriving in between is consumed for nothing and the cloud waits forever (seen as a silently
/// missing pose in bench/ros_overhead). The ledger tracks the clouds in the filter; collect()
/// finds those whose odometry has been available for a while but were never delivered: to be
/// re-added (in order) when nothing newer was delivered since, else lost; both counted.
/// Thread-safe (its own mutex; only the caller's `transformable` runs under it).
class TfFilterLedger {
 public:
  using Cloud = sensor_msgs::PointCloud2::ConstPtr;
  struct Stuck {
    std::vector<Cloud> readd;  ///< by stamp, oldest first: add them to the filter again
    std::size_t lost = 0;      ///< clouds overtaken by newer ones so far (0: none this time)
    std::size_t rescued = 0;   ///< clouds re-added so far (0: none this time)
  };
  void add(const Cloud& msg);
  /// A cloud left the filter (delivered or dropped); false when it was no longer tracked (a
  /// stale copy of a rescued cloud, or the ledger was cleared).
  bool leave(const Cloud& msg);
  void clear();
  /// Clouds older than `min_age` in the ledger whose odometry is `transformable` now.
  Stuck collect(const ros::WallTime& now, const ros::WallDuration& min_age,
                const std::function<bool(const ros::Time&)>& transformable);

 private:
  std::mutex mutex_;
  std::map<const sensor_msgs::PointCloud2*, std::pair<Cloud, ros::WallTime>> in_filter_;
  ros::Time newest_delivered_;
  std::size_t rescued_ = 0, lost_ = 0;
};

/// The clouds of the current instant (lasers > 1). Not thread-safe: the caller locks.
class LaserGroup {
 public:
  LaserGroup(int lasers, double merge_window) : lasers_(lasers), merge_window_(merge_window) {}
  /// Adds `cloud`; returns the groups to register now, in order: the previous group when this
  /// cloud is outside its merge window or repeats one of its lasers (a laser missed that
  /// round), and the group once it has a cloud from every laser.
  std::vector<std::vector<SlamCloud>> add(SlamCloud cloud);
  void clear() { group_.clear(); }

 private:
  int lasers_;
  double merge_window_;
  std::vector<SlamCloud> group_;
};

}  // namespace sparse_nav
