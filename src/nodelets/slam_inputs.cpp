#include "slam_inputs.hpp"

#include <algorithm>
#include <cmath>

#include "sparse_nav/ros/time_math.hpp"

namespace sparse_nav {

void TfFilterLedger::add(const Cloud& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  in_filter_[msg.get()] = {msg, ros::WallTime::now()};
}

bool TfFilterLedger::leave(const Cloud& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (in_filter_.erase(msg.get()) == 0) return false;
  if (msg->header.stamp > newest_delivered_) newest_delivered_ = msg->header.stamp;
  return true;
}

void TfFilterLedger::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  in_filter_.clear();
  newest_delivered_ = ros::Time();
}

TfFilterLedger::Stuck TfFilterLedger::collect(
    const ros::WallTime& now, const ros::WallDuration& min_age,
    const std::function<bool(const ros::Time&)>& transformable) {
  Stuck out;
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = in_filter_.begin(); it != in_filter_.end();) {
    const Cloud& msg = it->second.first;
    // Young clouds may just be on their way through the filter's queue.
    if (now - it->second.second < min_age || !transformable(msg->header.stamp)) {
      ++it;
      continue;
    }
    if (msg->header.stamp > newest_delivered_) {
      out.readd.push_back(msg);
      out.rescued = ++rescued_;
    } else {
      out.lost = ++lost_;
    }
    it = in_filter_.erase(it);
  }
  for (const auto& msg : out.readd) in_filter_[msg.get()] = {msg, now};
  std::sort(out.readd.begin(), out.readd.end(),
            [](const Cloud& a, const Cloud& b) { return a->header.stamp < b->header.stamp; });
  return out;
}

std::vector<std::vector<SlamCloud>> LaserGroup::add(SlamCloud cloud) {
  std::vector<std::vector<SlamCloud>> ready;
  const auto same_laser = [&](const SlamCloud& c) {
    return c.has_viewpoint && cloud.has_viewpoint &&
           (c.sensor.sensor_origin - cloud.sensor.sensor_origin).norm() < 1e-3;
  };
  if (!group_.empty() &&
      (std::abs(ros_time::secondsBetween(group_.front().stamp, cloud.stamp)) > merge_window_ ||
       std::any_of(group_.begin(), group_.end(), same_laser))) {
    ready.push_back(std::move(group_));  // a laser missed this round: register what came
    group_.clear();
  }
  group_.push_back(std::move(cloud));
  if (static_cast<int>(group_.size()) >= lasers_) {
    ready.push_back(std::move(group_));
    group_.clear();
  }
  return ready;
}

}  // namespace sparse_nav
