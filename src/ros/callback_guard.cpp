#include "sparse_nav/ros/callback_guard.hpp"

#include <ros/console.h>
#include <std_msgs/UInt64.h>

#include <string>
#include <utility>

namespace sparse_nav::ros_guard {

CallbackGuard::CallbackGuard(std::string node, double log_period)
    : node_(std::move(node)),
      log_period_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(log_period > 0.0 ? log_period : 0.0))) {}

void CallbackGuard::advertise(ros::NodeHandle& private_nh) {
  std::lock_guard<std::mutex> lock(log_mutex_);
  publisher_ = private_nh.advertise<std_msgs::UInt64>("callback_exceptions", 1, true);
  std_msgs::UInt64 msg;
  msg.data = caught_.load();
  publisher_.publish(msg);
}

void CallbackGuard::onException(const char* where, const char* what) noexcept {
  const std::uint64_t n = ++caught_;
  try {
    std::lock_guard<std::mutex> lock(log_mutex_);
    const auto now = std::chrono::steady_clock::now();
    if (logged_ == 0 || now - last_log_ >= log_period_) {
      const std::uint64_t unlogged = n - logged_ - 1;
      const std::string more =
          unlogged > 0 ? ", " + std::to_string(unlogged) + " not logged since the last" : "";
      ROS_ERROR(
          "%s: exception in callback '%s', skipped and carrying on: %s (%llu caught so far%s)",
          node_.c_str(), where, what, static_cast<unsigned long long>(n), more.c_str());
      last_log_ = now;
      logged_ = n;
    }
    if (publisher_) {
      std_msgs::UInt64 msg;
      msg.data = n;
      publisher_.publish(msg);
    }
  } catch (...) {  // logging or publishing failed (e.g. out of memory): the count stays
  }
}

}  // namespace sparse_nav::ros_guard
