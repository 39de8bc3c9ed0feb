#pragma once
// What the consumers send back (pose per scan, trajectory, map); filled on the spinner thread,
// read by the main thread.

#include "replay.hpp"

namespace sparse_nav::bag_player {

/// What the consumers send back; filled on the spinner thread, read by the main thread.
class Results {
 public:
  void onPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    poses_.insert(msg->header.stamp);
    published_.emplace(msg->header.stamp, conv::fromPoseMsg(msg->pose.pose));
    changed_.notify_all();
  }
  void onTrajectory(const nav_msgs::Path::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    trajectory_ = msg;
    ++trajectories_;
    map_after_trajectory_ = false;
    changed_.notify_all();
  }
  void onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    map_ = msg;
    map_after_trajectory_ = true;
    changed_.notify_all();
  }
  /// Waits up to `seconds` (wall) for a pose stamped `stamp`, calling `idle` every 10 ms;
  /// false on timeout, shutdown, or when `idle` returns false (stop waiting).
  template <typename Idle>
  bool waitForPose(const ros::Time& stamp, double seconds, Idle idle) {
    const auto deadline = WallClock::now() + std::chrono::duration<double>(seconds);
    std::unique_lock<std::mutex> lock(mutex_);
    while (!poses_.count(stamp)) {
      if (WallClock::now() >= deadline || !ros::ok()) return false;
      changed_.wait_for(lock, std::chrono::milliseconds(10));
      if (!poses_.count(stamp)) {
        lock.unlock();
        const bool go_on = idle();
        lock.lock();
        if (!go_on) return poses_.count(stamp) > 0;
      }
    }
    return true;
  }
  /// Waits for a trajectory holding every stamp of `stamps` (exactly those when `exact`; a
  /// scan given up on may still have been mapped late) and returns it.
  nav_msgs::Path::ConstPtr waitForTrajectory(const std::multiset<ros::Time>& stamps, bool exact,
                                             double seconds) {
    const auto deadline = WallClock::now() + std::chrono::duration<double>(seconds);
    std::unique_lock<std::mutex> lock(mutex_);
    while (ros::ok()) {
      if (trajectory_ && trajectory_->poses.size() >= stamps.size()) {
        std::multiset<ros::Time> got;
        for (const auto& p : trajectory_->poses) got.insert(p.header.stamp);
        if (exact ? got == stamps
                  : std::includes(got.begin(), got.end(), stamps.begin(), stamps.end()))
          return trajectory_;
      }
      if (changed_.wait_until(lock, deadline) == std::cv_status::timeout) break;
    }
    return nullptr;
  }
  /// Trajectories received so far.
  std::size_t trajectoryCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return trajectories_;
  }
  /// After a call that published a new trajectory before it answered (the Slam's ~optimize):
  /// waits for a trajectory beyond the first `count` (at most `seconds`), then `settle` s more
  /// (one published before the call may still have been on its way; a publisher's messages
  /// arrive in order, so the latest after that is the call's), and returns the latest.
  nav_msgs::Path::ConstPtr trajectoryAfter(std::size_t count, double seconds, double settle) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!changed_.wait_until(lock, WallClock::now() + std::chrono::duration<double>(seconds),
                             [&] { return trajectories_ > count || !ros::ok(); }) ||
        !ros::ok())
      return nullptr;
    lock.unlock();
    std::this_thread::sleep_for(std::chrono::duration<double>(settle));
    lock.lock();
    return trajectory_;
  }
  /// The latest map: one published after the final trajectory if it comes within `seconds`
  /// (the Slam timer publishes the map right after the trajectory when it changed), else the
  /// latched one (the map did not change since it).
  nav_msgs::OccupancyGrid::ConstPtr finalMap(double seconds) {
    const auto deadline = WallClock::now() + std::chrono::duration<double>(seconds);
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_until(lock, deadline, [&] { return map_after_trajectory_ || !ros::ok(); });
    return map_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::set<ros::Time> poses_;
  std::multimap<ros::Time, core::Pose2> published_;  ///< each pose message, as it came

 public:
  /// Each scan's pose as published (the first one per stamp), in `stamps` order.
  std::vector<io::StampedPose> published(const std::vector<ros::Time>& stamps) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<io::StampedPose> out;
    for (const ros::Time& t : stamps)
      if (const auto it = published_.find(t); it != published_.end())
        out.push_back({conv::toSeconds(t), it->second});
    return out;
  }

 private:
  nav_msgs::Path::ConstPtr trajectory_;
  std::size_t trajectories_ = 0;
  nav_msgs::OccupancyGrid::ConstPtr map_;
  bool map_after_trajectory_ = false;
};

}  // namespace sparse_nav::bag_player
