// The whole stack (sim_navigation.test): Simulator + LaserBridge + Slam (localization on the
// flat's map) + Planner + Controller. Scored against the simulator's ground truth. Every wait is
// on a condition with a deadline (wall time; the simulator runs at 5x).
#include <actionlib/client/simple_action_client.h>
#include <actionlib_msgs/GoalStatus.h>
#include <gtest/gtest.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sparse_nav/GoToPlace.h>
#include <std_msgs/UInt32.h>

#include <cmath>
#include <functional>
#include <mutex>
#include <string>

#include "sparse_nav/ros/conversions.hpp"
#include "wait_for.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;
using Client = actionlib::SimpleActionClient<move_base_msgs::MoveBaseAction>;

// config/places.yaml
const core::Pose2 kFridge(6.25, 3.6, 1.57);
const core::Pose2 kLivingRoom(3.5, 3.0, 1.57);

using test::waitFor;

class SimNavigation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    spinner_ = new ros::AsyncSpinner(2);
    spinner_->start();
    ros::NodeHandle nh;
    truth_sub_ = nh.subscribe("ground_truth", 10, &SimNavigation::onTruth);
    collisions_sub_ = nh.subscribe("collisions", 10, &SimNavigation::onCollisions);
    status_sub_ = nh.subscribe("controller/status", 10, &SimNavigation::onStatus);
    client_ = new Client("move_base", true);
    ASSERT_TRUE(client_->waitForServer(ros::Duration(60.0)));
    ASSERT_TRUE(ros::service::waitForService("planner/go_to_place", ros::Duration(60.0)));
    ASSERT_TRUE(waitFor(
        [] {
          std::lock_guard<std::mutex> lock(mutex_);
          return have_truth_;
        },
        60.0));
    // The planner builds its graph once Slam published the loaded map.
    ros::WallDuration(3.0).sleep();
  }
  static void TearDownTestSuite() {
    delete client_;
    spinner_->stop();
    delete spinner_;
  }
  static void onTruth(const nav_msgs::Odometry::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    truth_ = conv::fromPoseMsg(m->pose.pose);
    have_truth_ = true;
  }
  static void onCollisions(const std_msgs::UInt32::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    collisions_ = m->data;
  }
  static void onStatus(const actionlib_msgs::GoalStatus::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    status_ = *m;
    ++statuses_;
  }
  static core::Pose2 truth() {
    std::lock_guard<std::mutex> lock(mutex_);
    return truth_;
  }
  static std::uint32_t collisions() {
    std::lock_guard<std::mutex> lock(mutex_);
    return collisions_;
  }
  static void expectAt(const core::Pose2& goal) {
    const core::Pose2 p = truth();
    EXPECT_LT(std::hypot(p.x - goal.x, p.y - goal.y), 0.10) << "at " << p.x << ", " << p.y;
    EXPECT_LT(std::abs(core::normalizeAngle(p.yaw - goal.yaw)), 5.0 * M_PI / 180.0)
        << "yaw " << p.yaw;
  }

  static ros::AsyncSpinner* spinner_;
  static Client* client_;
  static ros::Subscriber truth_sub_, collisions_sub_, status_sub_;
  static std::mutex mutex_;
  static core::Pose2 truth_;
  static bool have_truth_;
  static std::uint32_t collisions_;
  static actionlib_msgs::GoalStatus status_;
  static int statuses_;
};

ros::AsyncSpinner* SimNavigation::spinner_ = nullptr;
Client* SimNavigation::client_ = nullptr;
ros::Subscriber SimNavigation::truth_sub_, SimNavigation::collisions_sub_,
    SimNavigation::status_sub_;
std::mutex SimNavigation::mutex_;
core::Pose2 SimNavigation::truth_;
bool SimNavigation::have_truth_ = false;
std::uint32_t SimNavigation::collisions_ = 0;
actionlib_msgs::GoalStatus SimNavigation::status_;
int SimNavigation::statuses_ = 0;

TEST_F(SimNavigation, MoveToTheFridge) {
  GoToPlace srv;
  srv.request.place = "Fridge";
  int before = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    before = statuses_;
  }
  ASSERT_TRUE(ros::service::call("planner/go_to_place", srv));
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  ASSERT_TRUE(waitFor(
      [&] {
        std::lock_guard<std::mutex> lock(mutex_);
        return statuses_ > before && status_.status != actionlib_msgs::GoalStatus::ACTIVE;
      },
      120.0))
      << "the controller did not finish";
  {
    std::lock_guard<std::mutex> lock(mutex_);
    EXPECT_EQ(status_.status, actionlib_msgs::GoalStatus::SUCCEEDED) << status_.text;
  }
  expectAt(kFridge);
  EXPECT_EQ(collisions(), 0u);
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
  EXPECT_EQ(collisions(), 0u);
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

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_navigation_test");
  return RUN_ALL_TESTS();
}
