// sim_one_worker.test: the whole stack on one manager worker thread. A move_base goal needs the
// Controller's make_plan call to the Planner and must end SUCCEEDED at the fridge. Every wait is
// on a condition with a wall-clock deadline.
#include <actionlib/client/simple_action_client.h>
#include <gtest/gtest.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <ros/ros.h>

#include <cmath>

#include "sparse_nav/ros/conversions.hpp"
#include "stack_watch.hpp"
#include "wait_for.hpp"

namespace sparse_nav {
namespace {

using Client = actionlib::SimpleActionClient<move_base_msgs::MoveBaseAction>;

TEST(SimOneWorker, AGoalIsPlannedAndReached) {
  ros::AsyncSpinner spinner(2);
  spinner.start();
  ros::NodeHandle nh;
  test::StackWatch watch;
  watch.start(nh);
  Client client("move_base", true);
  ASSERT_TRUE(client.waitForServer(ros::Duration(60.0)));
  ASSERT_TRUE(test::waitFor([&] { return watch.haveTruth(); }, 60.0));
  // The Planner builds its graph once Slam published the loaded map.
  ASSERT_TRUE(test::waitFor([&] { return watch.havePlannerGraph(); }, 60.0)) << "no planner graph";
  move_base_msgs::MoveBaseGoal g;
  g.target_pose.header.frame_id = "map";
  g.target_pose.pose = ros_conversions::toPoseMsg(test::kFridge);
  client.sendGoal(g);
  ASSERT_TRUE(test::waitFor([&] { return client.getState().isDone(); }, 150.0))
      << "no result: the Controller is stuck (its make_plan call never returned?)";
  EXPECT_EQ(client.getState(), actionlib::SimpleClientGoalState::SUCCEEDED)
      << client.getState().getText();
  const core::Pose2 p = watch.truth();
  EXPECT_LT(std::hypot(p.x - test::kFridge.x, p.y - test::kFridge.y), 0.10);
  EXPECT_EQ(watch.collisions(), 0u);
  watch.shutdown();
  spinner.stop();
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_one_worker_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
