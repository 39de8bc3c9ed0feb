#pragma once
// No exception leaves a callback: one nodelet's fault must never take down the manager (an
// exception escaping a roscpp callback terminates the whole process, and with it every nodelet
// in it). Each nodelet owns one CallbackGuard and registers every subscriber, timer, service,
// action and tf-filter callback through it. At the boundary the guard catches std::exception
// and anything else, logs it (the first at once, then at most once per log period, with the
// count), counts it, publishes the count on ~callback_exceptions (std_msgs/UInt64, latched, 0 at
// start) and returns: the message is skipped, a timer tick is lost, a service answers false
// (the caller's call() fails). Locks taken with RAII are released by the unwinding, so the node
// stays in a defined state and handles the next message normally.
//
//   guard_.advertise(getPrivateNodeHandle());
//   sub_ = nh.subscribe("scan", 10, guard_.message("scan", &Node::scanCallback, this));
//   timer_ = nh.createWallTimer(period, guard_.timer("map timer", &Node::onTimer, this));
//   srv_ = pnh.advertiseService("reset", guard_.service("~reset", &Node::reset, this));
//   filter->registerCallback([this](const M::ConstPtr& m) { guard_.run("cloud", [&] { f(m); }); });
//
// The guard must outlive the handles it wraps callbacks for: declare it before them.

#include <ros/node_handle.h>
#include <ros/publisher.h>

#include <atomic>
#include <boost/function.hpp>
#include <boost/shared_ptr.hpp>
#include <chrono>
#include <cstdint>
#include <exception>
#include <mutex>
#include <string>

namespace sparse_nav::ros_guard {

class CallbackGuard {
 public:
  /// `node`: the nodelet's name in the log ("Slam"); `log_period`: s between two logs.
  explicit CallbackGuard(std::string node, double log_period = 5.0);
  CallbackGuard(const CallbackGuard&) = delete;
  CallbackGuard& operator=(const CallbackGuard&) = delete;

  /// Publishes the count on `private_nh`'s ~callback_exceptions (latched; 0 now).
  void advertise(ros::NodeHandle& private_nh);

  /// Runs `fn()`; true when it returned, false when it threw (caught, counted, logged).
  template <typename Fn>
  bool run(const char* where, Fn&& fn) noexcept {
    try {
      fn();
      return true;
    } catch (const std::exception& e) {
      onException(where, e.what());
    } catch (...) {
      onException(where, "an exception not derived from std::exception");
    }
    return false;
  }

  /// For a service body: `fn()`'s result, or false when it threw.
  template <typename Fn>
  bool call(const char* where, Fn&& fn) noexcept {
    bool ok = false;
    run(where, [&] { ok = fn(); });
    return ok;
  }

  /// A subscriber callback (`&Node::callback, this`) wrapped in run(), for NodeHandle::subscribe.
  template <typename M, typename Obj>
  boost::function<void(const boost::shared_ptr<const M>&)> message(
      const char* where, void (Obj::*callback)(const boost::shared_ptr<const M>&), Obj* obj) {
    return [this, where, callback, obj](const boost::shared_ptr<const M>& msg) {
      run(where, [&] { (obj->*callback)(msg); });
    };
  }

  /// A timer callback (ros::TimerEvent or ros::WallTimerEvent) wrapped in run().
  template <typename Event, typename Obj>
  boost::function<void(const Event&)> timer(const char* where, void (Obj::*callback)(const Event&),
                                            Obj* obj) {
    return [this, where, callback, obj](const Event& event) {
      run(where, [&] { (obj->*callback)(event); });
    };
  }

  /// A service callback wrapped in call(), for NodeHandle::advertiseService.
  template <typename Req, typename Res, typename Obj>
  boost::function<bool(Req&, Res&)> service(const char* where, bool (Obj::*callback)(Req&, Res&),
                                            Obj* obj) {
    return [this, where, callback, obj](Req& req, Res& res) {
      return call(where, [&] { return (obj->*callback)(req, res); });
    };
  }

  /// Exceptions caught so far.
  std::uint64_t caught() const { return caught_.load(); }

 private:
  void onException(const char* where, const char* what) noexcept;

  const std::string node_;
  const std::chrono::steady_clock::duration log_period_;
  std::atomic<std::uint64_t> caught_{0};
  std::mutex log_mutex_;  ///< guards the two below and the publisher's use
  std::chrono::steady_clock::time_point last_log_{};
  std::uint64_t logged_ = 0;  ///< the count at the last log
  ros::Publisher publisher_;
};

}  // namespace sparse_nav::ros_guard
