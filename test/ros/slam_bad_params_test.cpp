// Bad parameters (see slam_bad_params.test): nodelets with bad parameters, loaded into the
// manager by this test (so that it hears their log), each log "... not started: parameter
// NAME ..." and advertise no topic or service; the manager survives (a good Slam in it answers
// its services). Plus the Slam parameter loader itself, case by case, on this node's private
// parameters.
#include <gtest/gtest.h>
#include <nodelet/NodeletLoad.h>
#include <ros/master.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <sparse_nav/SaveMap.h>

#include <string>
#include <vector>

#include "room_world.hpp"
#include "sparse_nav/ros/slam_params.hpp"

namespace sparse_nav {
namespace {

using ros_params::SlamParams;

bool startsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

struct BadNodelet {
  std::string name, type;
  std::function<void(ros::NodeHandle&)> params;  ///< on the nodelet's private namespace
  std::string refusal;                           ///< expected log text
};

TEST(SlamBadParams, NodeletsRefuseToStartAndTheManagerSurvives) {
  ros::NodeHandle nh;
  room::Waiter waiter;
  room::RosoutWatcher rosout(nh, waiter);
  ASSERT_TRUE(ros::service::waitForService("/good/slam/save_map", ros::Duration(30.0)))
      << "the good Slam did not start";
  ASSERT_TRUE(ros::service::waitForService("/manager/load_nodelet", ros::Duration(30.0)));
  // The manager's log reaches this node only once /rosout is connected: make the good Slam log
  // (a failed save) until its line arrives.
  bool connected = false;
  for (int attempt = 0; attempt < 60 && !connected; ++attempt) {
    SaveMap probe;
    probe.request.path = "/nonexistent/probe/map.snavmap";
    ros::service::call("/good/slam/save_map", probe);
    connected = rosout.waitForText("save_map failed", 0.5);
  }
  ASSERT_TRUE(connected) << "no log of the manager on /rosout";

  const std::vector<BadNodelet> bad = {
      {"/bad_mode/slam", "sparse_nav/Slam",
       [](ros::NodeHandle& n) { n.setParam("mode", "exploration"); },
       "Slam not started: parameter mode must be mapping or localization, got 'exploration'"},
      {"/bad_eps/slam", "sparse_nav/Slam", [](ros::NodeHandle& n) { n.setParam("eps_d", -0.2); },
       "Slam not started: parameter eps_d"},
      {"/bad_field/slam", "sparse_nav/Slam",
       [](ros::NodeHandle& n) { n.setParam("field/resolution", 0.0); },
       "Slam not started: parameter field/"},
      {"/bad_map_file/slam", "sparse_nav/Slam",
       [](ros::NodeHandle& n) {
         n.setParam("mode", "localization");
         n.setParam("map_file", "/nonexistent/sparse_nav/room.snavmap");
       },
       "Slam not started: parameter map_file: cannot open '/nonexistent/sparse_nav/room.snavmap'"},
      {"/bad_autosave/slam", "sparse_nav/Slam",
       [](ros::NodeHandle& n) { n.setParam("autosave_period", 30.0); },
       "Slam not started: parameter autosave_period > 0 needs map_file_out"},
      {"/negative_autosave/slam", "sparse_nav/Slam",
       [](ros::NodeHandle& n) {
         n.setParam("autosave_period", -1.0);
         n.setParam("map_file_out", "/tmp/sparse_nav_never_written.snavmap");
       },
       "Slam not started: parameter autosave_period must be in [0, 86400] s"},
      {"/bad_diagnostic_window/slam", "sparse_nav/Slam",
       [](ros::NodeHandle& n) { n.setParam("diagnostic_window", 1); },
       "Slam not started: parameter diagnostic_window must be in [2, 100000] scans"},
      {"/bad_diagnostic_period/slam", "sparse_nav/Slam",
       [](ros::NodeHandle& n) { n.setParam("diagnostic_period", 0.0); },
       "Slam not started: parameter diagnostic_period must be in [0.05, 3600] s"},
      {"/bad_continued_map/slam", "sparse_nav/Slam",
       [](ros::NodeHandle& n) {
         n.setParam("mode", "mapping");
         n.setParam("map_file", "/proc/version");  // exists, is no map
       },
       "Slam not started: parameter map_file: "},
      {"/bad_initial_pose/slam", "sparse_nav/Slam",
       [](ros::NodeHandle& n) {
         n.setParam("initial_pose", std::vector<double>{1.0, 2.0});
       },
       "Slam not started: parameter initial_pose"},
      {"/bad_window/laser_bridge", "sparse_nav/LaserBridge",
       [](ros::NodeHandle& n) {
         n.setParam("angle_min", 1.0);
         n.setParam("angle_max", 0.5);
       },
       "LaserBridge not started: parameter angle_min"},
      {"/bad_deskew/laser_bridge", "sparse_nav/LaserBridge",
       [](ros::NodeHandle& n) {
         n.setParam("deskew", true);
         n.setParam("odom_frame", "");
       },
       "LaserBridge not started: parameter odom_frame"},
  };
  for (const BadNodelet& b : bad) {
    ros::NodeHandle pnh(b.name);
    b.params(pnh);
    nodelet::NodeletLoad load;
    load.request.name = b.name;
    load.request.type = b.type;
    ASSERT_TRUE(ros::service::call("/manager/load_nodelet", load)) << b.name;
    EXPECT_TRUE(rosout.waitForText(b.refusal, 10.0)) << "no log line: " << b.refusal;
  }

  ros::master::V_TopicInfo topics;
  ASSERT_TRUE(ros::master::getTopics(topics));
  bool good_pose = false;
  for (const ros::master::TopicInfo& t : topics) {
    EXPECT_FALSE(startsWith(t.name, "/bad_")) << "a bad nodelet advertised " << t.name;
    good_pose = good_pose || t.name == "/good/pose";
  }
  EXPECT_TRUE(good_pose);
  for (const BadNodelet& b : bad)
    EXPECT_FALSE(ros::service::exists(b.name + "/save_map", false)) << b.name;

  // The manager is alive: the good Slam answers (and refuses a bad path with a reason).
  SaveMap save;
  save.request.path = "/nonexistent/dir/map.snavmap";
  ASSERT_TRUE(ros::service::call("/good/slam/save_map", save));
  EXPECT_FALSE(save.response.success);
  EXPECT_NE(save.response.message.find("/nonexistent/dir"), std::string::npos);
}

/// loadSlamParams on a fresh private namespace with `setup` applied.
std::string load(const std::string& ns, const std::function<void(ros::NodeHandle&)>& setup,
                 SlamParams* out = nullptr) {
  ros::NodeHandle pnh("~" + ns);
  setup(pnh);
  SlamParams p;
  const std::string error = ros_params::loadSlamParams(pnh, p);
  if (out) *out = p;
  return error;
}

TEST(SlamParamsLoader, DefaultsAndEachBadValue) {
  SlamParams p;
  EXPECT_EQ(load(
                "defaults", [](ros::NodeHandle&) {}, &p),
            "");
  EXPECT_EQ(p.mode, SlamParams::Mode::kMapping);
  EXPECT_TRUE(p.odometry());
  EXPECT_FALSE(p.initial_pose);

  EXPECT_EQ(load(
                "loc",
                [](ros::NodeHandle& n) {
                  n.setParam("mode", "localization");
                  n.setParam("initial_pose", std::vector<double>{1.0, -2.0, 0.5});
                  n.setParam("odom_frame", "");
                },
                &p),
            "");
  EXPECT_EQ(p.mode, SlamParams::Mode::kLocalization);
  EXPECT_TRUE(p.mapper.localization_only);
  EXPECT_FALSE(p.odometry());
  ASSERT_TRUE(p.initial_pose);
  EXPECT_DOUBLE_EQ(p.initial_pose->y, -2.0);

  const std::vector<std::pair<std::string, std::function<void(ros::NodeHandle&)>>> bad = {
      {"parameter mode", [](ros::NodeHandle& n) { n.setParam("mode", "Mapping"); }},
      {"parameter mode", [](ros::NodeHandle& n) { n.setParam("mode", 3); }},
      {"parameter initial_pose",
       [](ros::NodeHandle& n) {
         n.setParam("initial_pose", std::vector<double>{1.0, 2.0});
       }},
      {"parameter initial_pose", [](ros::NodeHandle& n) { n.setParam("initial_pose", "0 0 0"); }},
      {"parameter tf_queue_size", [](ros::NodeHandle& n) { n.setParam("tf_queue_size", 0); }},
      {"parameter map_publish_period",
       [](ros::NodeHandle& n) { n.setParam("map_publish_period", 0.0); }},
      {"parameter odom_frame", [](ros::NodeHandle& n) { n.setParam("odom_frame", "base_link"); }},
      {"parameter map_frame", [](ros::NodeHandle& n) { n.setParam("map_frame", "odom"); }},
      {"parameter base_frame", [](ros::NodeHandle& n) { n.setParam("base_frame", ""); }},
      {"parameter field/", [](ros::NodeHandle& n) { n.setParam("field/resolution", -1.0); }},
      {"parameter eps_d", [](ros::NodeHandle& n) { n.setParam("eps_d", "big"); }},
      {"parameter localization_only",
       [](ros::NodeHandle& n) {
         n.setParam("mode", "mapping");
         n.setParam("localization_only", true);
       }},
  };
  int i = 0;
  for (const auto& [expected, setup] : bad) {
    const std::string error = load("bad" + std::to_string(i++), setup);
    EXPECT_TRUE(startsWith(error, expected))
        << "expected '" << expected << "...', got '" << error << "'";
  }
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  return sparse_nav::room::runRosTests(argc, argv, "slam_bad_params_test");
}
