// Simulators with bad parameters (see simulator_bad_params.test) refuse to start, each with an
// error on /rosout that names the parameter, and none of them drives /clock. The test loads
// each Simulator itself (the manager's load_nodelet service) after subscribing to /rosout.
#include <gtest/gtest.h>
#include <nodelet/NodeletLoad.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <rosgraph_msgs/Log.h>

#include <chrono>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace {

std::mutex g_mutex;
std::vector<std::string> g_errors;
int g_clocks = 0;

bool sawError(const std::string& text) {
  std::lock_guard<std::mutex> lock(g_mutex);
  for (const std::string& e : g_errors)
    if (e.find("Simulator not started") != std::string::npos && e.find(text) != std::string::npos)
      return true;
  return false;
}

void onLog(const rosgraph_msgs::Log::ConstPtr& m) {
  if (m->level < rosgraph_msgs::Log::ERROR) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  g_errors.push_back(m->msg);
}

void onClock(const rosgraph_msgs::Clock::ConstPtr&) {
  std::lock_guard<std::mutex> lock(g_mutex);
  ++g_clocks;
}

struct BadCase {
  const char* name;      ///< nodelet name (its private namespace)
  const char* expected;  ///< text the error must contain
  std::function<void(const std::string& ns)> set;
};

TEST(SimulatorBadParams, EachRefusesNamingTheParameter) {
  std::string world;
  ASSERT_TRUE(ros::param::get("~world", world));
  ASSERT_TRUE(ros::service::waitForService("/manager/load_nodelet", ros::Duration(30.0)));
  const std::vector<BadCase> cases = {
      {"bad_speedup", "parameter speedup",
       [](const std::string& ns) { ros::param::set(ns + "/speedup", -3.0); }},
      {"bad_start", "parameter start_x",
       [](const std::string& ns) {
         ros::param::set(ns + "/start_x", 5.05);  // inside the living room / kitchen wall
         ros::param::set(ns + "/start_y", 4.0);
       }},
      {"bad_world", "parameter world",
       [](const std::string& ns) {
         ros::param::set(ns + "/world", std::string("/nonexistent/world.yaml"));
       }},
      {"bad_beams", "parameter laser/beams",
       [](const std::string& ns) { ros::param::set(ns + "/laser/beams", 1); }},
      {"bad_frame", "parameter odom_frame",
       [](const std::string& ns) { ros::param::set(ns + "/odom_frame", std::string("")); }},
      {"bad_type", "parameter step",
       [](const std::string& ns) { ros::param::set(ns + "/step", std::string("fast")); }},
  };
  for (const BadCase& c : cases) {
    const std::string ns = "/" + std::string(c.name);
    if (std::string(c.name) != "bad_world") ros::param::set(ns + "/world", world);
    c.set(ns);
    nodelet::NodeletLoad load;
    load.request.name = ns;
    load.request.type = "sparse_nav/Simulator";
    ASSERT_TRUE(ros::service::call("/manager/load_nodelet", load)) << c.name;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!sawError(c.expected) && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_TRUE(sawError(c.expected)) << "no error naming '" << c.expected << "'";
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  std::lock_guard<std::mutex> lock(g_mutex);
  EXPECT_EQ(g_clocks, 0) << "a refused simulator must not drive /clock";
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "simulator_bad_params_test");
  ros::NodeHandle nh;
  ros::Subscriber log_sub = nh.subscribe("/rosout", 100, onLog);
  ros::Subscriber clock_sub = nh.subscribe("/clock", 10, onClock);
  ros::AsyncSpinner spinner(1);
  spinner.start();
  // Let the /rosout subscription connect to the manager's publisher before loading anything.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (log_sub.getNumPublishers() == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}
