#pragma once
// The rostests' check that no callback threw: every nodelet publishes ~callback_exceptions
// (std_msgs/UInt64, latched, the count its ros_guard::CallbackGuard caught). Watch them from
// the start of a test suite, then expect a 0 from each node at its end.

#include <ros/ros.h>
#include <std_msgs/UInt64.h>

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace sparse_nav::test {

class CallbackExceptionWatch {
 public:
  /// Subscribes to /<node>/callback_exceptions of each node.
  void watch(ros::NodeHandle& nh, const std::vector<std::string>& nodes) {
    nodes_ = nodes;
    for (const std::string& node : nodes)
      subs_.push_back(
          nh.subscribe<std_msgs::UInt64>("/" + node + "/callback_exceptions", 1,
                                         [this, node](const std_msgs::UInt64::ConstPtr& m) {
                                           std::lock_guard<std::mutex> lock(mutex_);
                                           counts_[node] = m->data;
                                         }));
  }
  /// "" when every node reported 0; else which did not report, or how many each caught.
  std::string problems() {
    ros::WallDuration(0.5).sleep();  // the latched counters
    std::lock_guard<std::mutex> lock(mutex_);
    std::string out;
    for (const std::string& node : nodes_) {
      const auto it = counts_.find(node);
      if (it == counts_.end())
        out += "no ~callback_exceptions from " + node + "; ";
      else if (it->second != 0)
        out += node + " caught " + std::to_string(it->second) + " exceptions in its callbacks; ";
    }
    return out;
  }
  void shutdown() { subs_.clear(); }

 private:
  std::vector<std::string> nodes_;
  std::vector<ros::Subscriber> subs_;
  std::mutex mutex_;
  std::map<std::string, std::uint64_t> counts_;
};

}  // namespace sparse_nav::test
