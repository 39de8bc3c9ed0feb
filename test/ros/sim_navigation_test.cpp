// The whole stack (sim_navigation.test): Simulator + LaserBridge + Slam (localization on the
// flat's map) + Planner + Controller. Scored against the simulator's ground truth. Every wait is
// on a condition with a deadline (wall time; the simulator runs at 5x).
#include <actionlib/client/simple_action_client.h>
#include <geometry_msgs/PointStamped.h>
#include <gtest/gtest.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <nav_msgs/GetPlan.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <sparse_nav/GoToPlace.h>
#include <Eigen/Core>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "sparse_nav/ros/conversions.hpp"
#include "stack_watch.hpp"
#include "wait_for.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;
using Client = actionlib::SimpleActionClient<move_base_msgs::MoveBaseAction>;

using test::kFridge;
using test::kLivingRoom;
using test::StackWatch;
using test::waitFor;

class SimNavigation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    spinner_ = new ros::AsyncSpinner(2);
    spinner_->start();
    ros::NodeHandle nh;
    watch_ = new StackWatch;
    watch_->start(nh);
    log_sub_ = nh.subscribe("/rosout", 100, &SimNavigation::onLog);
    client_ = new Client("move_base", true);
    ASSERT_TRUE(client_->waitForServer(ros::Duration(60.0)));
    ASSERT_TRUE(ros::service::waitForService("planner/go_to_place", ros::Duration(60.0)));
    ASSERT_TRUE(waitFor([] { return watch_->haveTruth(); }, 60.0));
    // The Planner builds its graph once Slam published the loaded map.
    ASSERT_TRUE(waitFor([] { return watch_->havePlannerGraph(); }, 60.0)) << "no planner graph";
  }
  static void TearDownTestSuite() {
    delete client_;
    log_sub_.shutdown();
    watch_->shutdown();
    spinner_->stop();
    delete spinner_;
    delete watch_;
  }
  static void onLog(const rosgraph_msgs::Log::ConstPtr& m) {
    if (m->msg.find("replanned while blocked") != std::string::npos) ++replans_;
  }
  static void expectAt(const core::Pose2& goal) {
    const core::Pose2 p = watch_->truth();
    EXPECT_LT(std::hypot(p.x - goal.x, p.y - goal.y), 0.10) << "at " << p.x << ", " << p.y;
    EXPECT_LT(std::abs(core::normalizeAngle(p.yaw - goal.yaw)), 5.0 * M_PI / 180.0)
        << "yaw " << p.yaw;
  }

  static ros::AsyncSpinner* spinner_;
  static Client* client_;
  static StackWatch* watch_;
  static ros::Subscriber log_sub_;
  static std::atomic<int> replans_;
};

ros::AsyncSpinner* SimNavigation::spinner_ = nullptr;
Client* SimNavigation::client_ = nullptr;
StackWatch* SimNavigation::watch_ = nullptr;
ros::Subscriber SimNavigation::log_sub_;
std::atomic<int> SimNavigation::replans_{0};

TEST_F(SimNavigation, MoveToTheFridge) {
  GoToPlace srv;
  srv.request.place = "Fridge";
  const int before = watch_->statuses();
  ASSERT_TRUE(ros::service::call("planner/go_to_place", srv));
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  const auto status = watch_->waitForGoalEnd(before, 120.0);
  ASSERT_TRUE(status) << "the controller did not finish";
  EXPECT_EQ(status->status, actionlib_msgs::GoalStatus::SUCCEEDED) << status->text;
  expectAt(kFridge);
  EXPECT_EQ(watch_->collisions(), 0u);
}

TEST_F(SimNavigation, MoveBaseGoalSucceeds) {
  move_base_msgs::MoveBaseGoal g;
  g.target_pose.header.frame_id = "map";
  g.target_pose.pose = conv::toPoseMsg(kLivingRoom);
  client_->sendGoal(g);
  ASSERT_TRUE(waitFor([] { return client_->getState().isDone(); }, 120.0));
  EXPECT_EQ(client_->getState(), actionlib::SimpleClientGoalState::SUCCEEDED)
      << client_->getState().getText();
  expectAt(kLivingRoom);
  EXPECT_EQ(watch_->collisions(), 0u);
}

TEST_F(SimNavigation, GoalInsideAWallIsAbortedWithTheReason) {
  move_base_msgs::MoveBaseGoal g;
  g.target_pose.header.frame_id = "map";
  g.target_pose.pose = conv::toPoseMsg(core::Pose2(2.45, 4.9, 0.0));  // inside a wall
  client_->sendGoal(g);
  ASSERT_TRUE(waitFor([] { return client_->getState().isDone(); }, 60.0));
  EXPECT_EQ(client_->getState(), actionlib::SimpleClientGoalState::ABORTED);
  EXPECT_NE(client_->getState().getText().find("no plan"), std::string::npos)
      << client_->getState().getText();
}

/// Puts a box (radius 0.15 m, config/simulator.yaml) into the simulated world at `at`.
void addBox(const Eigen::Vector2d& at) {
  ros::NodeHandle nh;
  static ros::Publisher pub =
      nh.advertise<geometry_msgs::PointStamped>("simulator/add_obstacle", 1, true);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0; }, 30.0));
  geometry_msgs::PointStamped p;
  p.header.frame_id = "map";
  p.point.x = at.x();
  p.point.y = at.y();
  pub.publish(p);
  ros::WallDuration(1.0).sleep();  // one callback of the simulator's queue
}

/// The point `distance` along the robot's current plan to `goal`.
Eigen::Vector2d alongPlan(const core::Pose2& goal, double distance) {
  nav_msgs::GetPlan plan;  // from the robot (empty start frame)
  plan.request.goal.header.frame_id = "map";
  plan.request.goal.pose = conv::toPoseMsg(goal);
  EXPECT_TRUE(ros::service::call("make_plan", plan));
  const auto& poses = plan.response.plan.poses;
  EXPECT_GE(poses.size(), 2u);
  if (poses.empty()) return {goal.x, goal.y};
  Eigen::Vector2d at(poses.back().pose.position.x, poses.back().pose.position.y);
  double along = 0.0;
  for (std::size_t i = 1; i < poses.size(); ++i) {
    const Eigen::Vector2d a(poses[i - 1].pose.position.x, poses[i - 1].pose.position.y);
    const Eigen::Vector2d b(poses[i].pose.position.x, poses[i].pose.position.y);
    const double length = (b - a).norm();
    if (along + length >= distance && length > 0.0)
      return a + (b - a) * ((distance - along) / length);
    along += length;
  }
  return at;
}

// The last two leave boxes in the flat. First a box the map does not know on the planned path to
// the fridge (from the living room: in the door to the kitchen, 1.5 m along): the planner sees it
// in the scans (live obstacles) and the robot goes the other way, through the hallway, and
// reaches the fridge without touching it.
TEST_F(SimNavigation, BoxOnThePathIsPassedTheOtherWay) {
  const Eigen::Vector2d box = alongPlan(kFridge, 1.5);
  addBox(box);
  const std::uint32_t collisions_before = watch_->collisions();
  watch_->watchClearance(box);
  move_base_msgs::MoveBaseGoal g;
  g.target_pose.header.frame_id = "map";
  g.target_pose.pose = conv::toPoseMsg(kFridge);
  client_->sendGoal(g);
  ASSERT_TRUE(waitFor([] { return client_->getState().isDone(); }, 150.0));
  EXPECT_EQ(client_->getState(), actionlib::SimpleClientGoalState::SUCCEEDED)
      << client_->getState().getText() << " (box at " << box.x() << ", " << box.y() << ")";
  expectAt(kFridge);
  EXPECT_EQ(watch_->collisions(), collisions_before);
  // The box (0.15 m) never came inside the simulated footprint (0.2 m).
  EXPECT_GT(watch_->closestApproach(), 0.15 + 0.2) << "box at " << box.x() << ", " << box.y();
}

// Then a box in the bathroom's only door (0.9 m wide: 0.3 m beside the box, too narrow for the
// robot): no way round exists. The robot stops in front of it, replans while blocked (every
// plan says the live obstacles block the way) and aborts "blocked" after blocked_timeout.
TEST_F(SimNavigation, NoWayRoundTheBoxAbortsBlocked) {
  const core::Pose2 bathroom(9.2, 0.8, 0.0);  // config/places.yaml
  const Eigen::Vector2d box(8.45, 0.8);       // the door in the wall x = 8.4..8.5, y 0.35..1.25
  addBox(box);
  const std::uint32_t collisions_before = watch_->collisions();
  watch_->watchClearance(box);
  replans_ = 0;
  move_base_msgs::MoveBaseGoal g;
  g.target_pose.header.frame_id = "map";
  g.target_pose.pose = conv::toPoseMsg(bathroom);
  client_->sendGoal(g);
  ASSERT_TRUE(waitFor([] { return client_->getState().isDone(); }, 150.0));
  EXPECT_EQ(client_->getState(), actionlib::SimpleClientGoalState::ABORTED);
  EXPECT_NE(client_->getState().getText().find("blocked"), std::string::npos)
      << client_->getState().getText();
  EXPECT_EQ(watch_->collisions(), collisions_before);
  EXPECT_GT(watch_->closestApproach(), 0.15 + 0.2);
  const core::Pose2 at = watch_->truth();
  EXPECT_GT(std::hypot(at.x - bathroom.x, at.y - bathroom.y), 0.5) << "it got past?";
  EXPECT_GT(replans_.load(), 0) << "it never replanned while blocked";
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_navigation_test");
  return RUN_ALL_TESTS();
}
