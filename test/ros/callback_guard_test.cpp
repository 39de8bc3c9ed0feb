// ros_guard::CallbackGuard (ros/callback_guard.hpp): what throws inside is caught, counted and
// logged; the adapters keep the callback's result (no roscore needed: nothing is advertised).
#include <gtest/gtest.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>

#include <stdexcept>
#include <string>

#include "sparse_nav/ros/callback_guard.hpp"

namespace sparse_nav {
namespace {

struct Node {
  int messages = 0, ticks = 0;
  void onMessage(const std_msgs::String::ConstPtr& msg) {
    if (msg->data == "bad") throw std::runtime_error("bad message");
    if (msg->data == "worse") throw 42;  // not a std::exception
    ++messages;
  }
  void onTick(const int&) { throw std::out_of_range("tick"); }
  bool onService(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    if (res.message == "throw") throw std::logic_error("service");
    res.success = true;
    return true;
  }
};

TEST(CallbackGuard, CatchesCountsAndCarriesOn) {
  ros_guard::CallbackGuard guard("Test", 0.0);
  Node node;
  const auto callback = guard.message("topic", &Node::onMessage, &node);
  auto msg = [](const std::string& text) {
    std_msgs::String::Ptr m(new std_msgs::String);
    m->data = text;
    return std_msgs::String::ConstPtr(m);
  };
  EXPECT_NO_THROW(callback(msg("bad")));
  EXPECT_NO_THROW(callback(msg("worse")));
  callback(msg("good"));
  EXPECT_EQ(node.messages, 1);  // the good one after two faults
  EXPECT_EQ(guard.caught(), 2u);

  const auto tick = guard.timer("timer", &Node::onTick, &node);
  EXPECT_NO_THROW(tick(0));
  EXPECT_EQ(guard.caught(), 3u);

  EXPECT_TRUE(guard.run("ok", [] {}));
  EXPECT_FALSE(guard.run("fails", [] { throw std::bad_alloc(); }));
  EXPECT_EQ(guard.caught(), 4u);
}

TEST(CallbackGuard, ServicesAnswerFalseWhenTheyThrow) {
  ros_guard::CallbackGuard guard("Test");
  Node node;
  const auto service = guard.service("~srv", &Node::onService, &node);
  std_srvs::Trigger::Request req;
  std_srvs::Trigger::Response res;
  EXPECT_TRUE(service(req, res));
  EXPECT_TRUE(res.success);
  res.success = false;
  res.message = "throw";
  EXPECT_FALSE(service(req, res));
  EXPECT_EQ(guard.caught(), 1u);
  EXPECT_FALSE(guard.call("returns false", [] { return false; }));
  EXPECT_EQ(guard.caught(), 1u);
}

}  // namespace
}  // namespace sparse_nav
