// The Controller nodelet (controller_node.test) against a kinematic robot in this test: cmd_vel is
// integrated as a unicycle at 100 Hz and broadcast as tf map -> base_link; scans (181 beams,
// 180 deg) see an optional disc obstacle; make_plan is a fake that returns the straight line to
// the goal (and nothing for goals with x > 50). Every wait is on a condition with a deadline.
#include <actionlib/client/simple_action_client.h>
#include <actionlib_msgs/GoalStatus.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <nav_msgs/GetPlan.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sparse_nav/ros/conversions.hpp"
#include "wait_for.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;
using Client = actionlib::SimpleActionClient<move_base_msgs::MoveBaseAction>;

// config/controller.yaml's limits.
constexpr double kMaxV = 0.5, kMaxW = 1.5, kMaxA = 0.8, kMaxAlpha = 3.0;

using test::waitFor;

struct Command {
  double v, w;
  ros::WallTime received;
};

/// The robot, the laser and the planner the controller talks to.
class World {
 public:
  World() {
    cmd_sub_ = nh_.subscribe("cmd_vel", 100, &World::onCmd, this);
    scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("scan", 1);
    plan_srv_ = nh_.advertiseService("make_plan", &World::onMakePlan, this);
    geometry_msgs::TransformStamped laser;
    laser.header.stamp = ros::Time::now();
    laser.header.frame_id = "base_link";
    laser.child_frame_id = "laser";
    laser.transform = conv::toTransformMsg(core::Pose2(0.1, 0.0, 0.0));
    static_tf_.sendTransform(laser);
    thread_ = std::thread([this] { run(); });
  }
  ~World() {
    stop_ = true;
    thread_.join();
  }

  core::Pose2 pose() {
    std::lock_guard<std::mutex> lock(mutex_);
    return pose_;
  }
  void setPose(const core::Pose2& p) {
    std::lock_guard<std::mutex> lock(mutex_);
    pose_ = p;
  }
  void setObstacle(std::optional<Eigen::Vector2d> o) {
    std::lock_guard<std::mutex> lock(mutex_);
    obstacle_ = o;
  }
  std::vector<Command> commands() {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_;
  }
  void clearCommands() {
    std::lock_guard<std::mutex> lock(mutex_);
    commands_.clear();
  }
  int planCalls() const { return plan_calls_; }
  double minObstacleDistance() {
    std::lock_guard<std::mutex> lock(mutex_);
    return min_obstacle_distance_;
  }
  void resetObstacleDistance() {
    std::lock_guard<std::mutex> lock(mutex_);
    min_obstacle_distance_ = std::numeric_limits<double>::infinity();
  }

 private:
  static constexpr double kObstacleRadius = 0.1;

  void onCmd(const geometry_msgs::Twist::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    cmd_ = {msg->linear.x, msg->angular.z};
    commands_.push_back({msg->linear.x, msg->angular.z, ros::WallTime::now()});
  }

  bool onMakePlan(nav_msgs::GetPlan::Request& req, nav_msgs::GetPlan::Response& res) {
    ++plan_calls_;
    const core::Pose2 start = pose();
    const core::Pose2 goal = conv::fromPoseMsg(req.goal.pose);
    res.plan.header.frame_id = "map";
    res.plan.header.stamp = ros::Time::now();
    if (goal.x > 50.0) return true;  // "unreachable": an empty path
    const int n = 20;
    for (int i = 0; i <= n; ++i) {
      const double t = static_cast<double>(i) / n;
      geometry_msgs::PoseStamped p;
      p.header = res.plan.header;
      p.pose =
          conv::toPoseMsg(core::Pose2(start.x + t * (goal.x - start.x),
                                      start.y + t * (goal.y - start.y), i == n ? goal.yaw : 0.0));
      res.plan.poses.push_back(p);
    }
    return true;
  }

  void run() {
    const double dt = 0.01;
    int tick = 0;
    ros::WallRate rate(1.0 / dt);
    while (!stop_ && ros::ok()) {
      core::Pose2 p;
      std::optional<Eigen::Vector2d> obstacle;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        pose_.x += cmd_.v * std::cos(pose_.yaw) * dt;
        pose_.y += cmd_.v * std::sin(pose_.yaw) * dt;
        pose_.yaw = core::normalizeAngle(pose_.yaw + cmd_.w * dt);
        p = pose_;
        obstacle = obstacle_;
        if (obstacle)
          min_obstacle_distance_ =
              std::min(min_obstacle_distance_, (*obstacle - p.translation()).norm());
      }
      const ros::Time now = ros::Time::now();
      if (tick % 2 == 0) {
        geometry_msgs::TransformStamped t;
        t.header.stamp = now;
        t.header.frame_id = "map";
        t.child_frame_id = "base_link";
        t.transform = conv::toTransformMsg(p);
        tf_.sendTransform(t);
      }
      if (tick % 5 == 0) publishScan(p, obstacle, now);
      ++tick;
      rate.sleep();
    }
  }

  void publishScan(const core::Pose2& base, const std::optional<Eigen::Vector2d>& obstacle,
                   const ros::Time& stamp) {
    sensor_msgs::LaserScan::Ptr scan(new sensor_msgs::LaserScan);
    scan->header.stamp = stamp;
    scan->header.frame_id = "laser";
    scan->angle_min = -M_PI / 2;
    scan->angle_increment = M_PI / 180;
    scan->angle_max = scan->angle_min + 180 * scan->angle_increment;
    scan->range_min = 0.05;
    scan->range_max = 10.0;
    scan->ranges.assign(181, std::numeric_limits<float>::infinity());  // no return
    if (obstacle) {
      const core::Pose2 laser = base * core::Pose2(0.1, 0.0, 0.0);
      const Eigen::Vector2d rel = laser.inverse().transform(*obstacle);  // in the laser frame
      for (int i = 0; i <= 180; ++i) {
        const double a = scan->angle_min + i * scan->angle_increment;
        const Eigen::Vector2d d(std::cos(a), std::sin(a));
        const double along = rel.dot(d);
        const double off2 = rel.squaredNorm() - along * along;
        if (along > 0.0 && off2 < kObstacleRadius * kObstacleRadius)
          scan->ranges[i] =
              static_cast<float>(along - std::sqrt(kObstacleRadius * kObstacleRadius - off2));
      }
    }
    scan_pub_.publish(scan);
  }

  ros::NodeHandle nh_;
  ros::Subscriber cmd_sub_;
  ros::Publisher scan_pub_;
  ros::ServiceServer plan_srv_;
  tf2_ros::TransformBroadcaster tf_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  std::mutex mutex_;
  core::Pose2 pose_;
  struct {
    double v = 0.0, w = 0.0;
  } cmd_;
  std::optional<Eigen::Vector2d> obstacle_;
  double min_obstacle_distance_ = std::numeric_limits<double>::infinity();
  std::vector<Command> commands_;
  std::atomic<int> plan_calls_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

class ControllerNode : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    spinner_ = new ros::AsyncSpinner(3);
    spinner_->start();
    world_ = new World;
    client_ = new Client("move_base", false);
    ASSERT_TRUE(client_->waitForServer(ros::Duration(30.0))) << "no move_base action server";
    ros::NodeHandle nh;
    status_sub_ = nh.subscribe("controller/status", 10, &ControllerNode::onStatus);
    plan_pub_ = nh.advertise<nav_msgs::Path>("plan", 1);
  }
  static void TearDownTestSuite() {
    delete client_;
    delete world_;
    spinner_->stop();
    delete spinner_;
  }
  static void onStatus(const actionlib_msgs::GoalStatus::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(status_mutex_);
    statuses_.push_back(*msg);
  }

  static move_base_msgs::MoveBaseGoal goal(double x, double y, double yaw) {
    move_base_msgs::MoveBaseGoal g;
    g.target_pose.header.frame_id = "map";
    g.target_pose.header.stamp = ros::Time::now();
    g.target_pose.pose = conv::toPoseMsg(core::Pose2(x, y, yaw));
    return g;
  }
  static bool robotStopped() {
    const auto c = world_->commands();
    return !c.empty() && c.back().v == 0.0 && c.back().w == 0.0;
  }

  static ros::AsyncSpinner* spinner_;
  static World* world_;
  static Client* client_;
  static ros::Subscriber status_sub_;
  static ros::Publisher plan_pub_;
  static std::mutex status_mutex_;
  static std::vector<actionlib_msgs::GoalStatus> statuses_;
};

ros::AsyncSpinner* ControllerNode::spinner_ = nullptr;
World* ControllerNode::world_ = nullptr;
Client* ControllerNode::client_ = nullptr;
ros::Subscriber ControllerNode::status_sub_;
ros::Publisher ControllerNode::plan_pub_;
std::mutex ControllerNode::status_mutex_;
std::vector<actionlib_msgs::GoalStatus> ControllerNode::statuses_;

TEST_F(ControllerNode, ActionGoalReachedWithinToleranceAndLimits) {
  world_->setPose(core::Pose2(0.0, 0.0, 0.0));
  world_->clearCommands();
  client_->sendGoal(goal(2.0, 1.0, M_PI / 2));
  ASSERT_TRUE(client_->waitForResult(ros::Duration(60.0))) << "no result within 60 s";
  EXPECT_EQ(client_->getState(), actionlib::SimpleClientGoalState::SUCCEEDED)
      << client_->getState().getText();
  const core::Pose2 p = world_->pose();
  EXPECT_LT(std::hypot(p.x - 2.0, p.y - 1.0), 0.10);
  EXPECT_LT(std::abs(core::normalizeAngle(p.yaw - M_PI / 2)), 5.0 * M_PI / 180.0);

  // Limits on every published command; accelerations against the receive-time gap plus one
  // control period (20 Hz) of jitter.
  ASSERT_TRUE(waitFor(robotStopped, 5.0));
  const auto c = world_->commands();
  ASSERT_GT(c.size(), 20u);
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_LE(std::abs(c[i].v), kMaxV + 1e-9);
    EXPECT_LE(std::abs(c[i].w), kMaxW + 1e-9);
    if (i == 0) continue;
    const double gap = (c[i].received - c[i - 1].received).toSec() + 0.05;
    EXPECT_LE(std::abs(c[i].v - c[i - 1].v), kMaxA * gap + 1e-9) << "at command " << i;
    EXPECT_LE(std::abs(c[i].w - c[i - 1].w), kMaxAlpha * gap + 1e-9) << "at command " << i;
  }
  // The first command starts from rest.
  EXPECT_LE(std::abs(c.front().v), kMaxA * 0.1 + 1e-9);
}

TEST_F(ControllerNode, UnreachableGoalIsAbortedWithTheReason) {
  client_->sendGoal(goal(100.0, 0.0, 0.0));
  ASSERT_TRUE(client_->waitForResult(ros::Duration(30.0)));
  EXPECT_EQ(client_->getState(), actionlib::SimpleClientGoalState::ABORTED);
  EXPECT_NE(client_->getState().getText().find("no plan"), std::string::npos)
      << client_->getState().getText();
}

TEST_F(ControllerNode, NonFiniteGoalIsAborted) {
  client_->sendGoal(goal(std::nan(""), 0.0, 0.0));
  ASSERT_TRUE(client_->waitForResult(ros::Duration(30.0)));
  EXPECT_EQ(client_->getState(), actionlib::SimpleClientGoalState::ABORTED);
  EXPECT_NE(client_->getState().getText().find("not finite"), std::string::npos);
}

TEST_F(ControllerNode, CancelStopsTheRobot) {
  world_->setPose(core::Pose2(0.0, 0.0, 0.0));
  client_->sendGoal(goal(5.0, 0.0, 0.0));
  ASSERT_TRUE(waitFor([] { return world_->pose().x > 0.3; }, 20.0)) << "never started moving";
  client_->cancelGoal();
  ASSERT_TRUE(client_->waitForResult(ros::Duration(10.0)));
  EXPECT_EQ(client_->getState(), actionlib::SimpleClientGoalState::PREEMPTED);
  EXPECT_TRUE(waitFor(robotStopped, 5.0)) << "still moving after the cancel";
  const double x = world_->pose().x;
  ros::WallDuration(0.5).sleep();
  EXPECT_NEAR(world_->pose().x, x, 1e-3) << "the robot must stand still";
}

TEST_F(ControllerNode, ObstacleStopsTheRobotItReplansThenAbortsBlocked) {
  world_->setPose(core::Pose2(0.0, 0.0, 0.0));
  world_->resetObstacleDistance();
  world_->setObstacle(Eigen::Vector2d(2.0, 0.0));  // on the straight path to (4, 0)
  const int calls_before = world_->planCalls();
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    statuses_.clear();
  }
  client_->sendGoal(goal(4.0, 0.0, 0.0));
  ASSERT_TRUE(client_->waitForResult(ros::Duration(90.0)));
  EXPECT_EQ(client_->getState(), actionlib::SimpleClientGoalState::ABORTED);
  EXPECT_NE(client_->getState().getText().find("blocked"), std::string::npos)
      << client_->getState().getText();
  // One plan for the goal, then replans while blocked (at once and every replan_period).
  EXPECT_GE(world_->planCalls() - calls_before, 3);
  // Stopped in front of it: the obstacle (radius 0.1) never came inside the footprint (0.25).
  EXPECT_GT(world_->minObstacleDistance(), 0.25 + 0.1);
  EXPECT_LT(world_->pose().x, 2.0);
  world_->setObstacle(std::nullopt);
  // Before the abort, each recovery behaviour was reported on ~status (ACTIVE + its text).
  std::vector<std::string> texts;
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    for (const auto& s : statuses_)
      if (s.status == actionlib_msgs::GoalStatus::ACTIVE) texts.push_back(s.text);
  }
  for (const char* behaviour : {"blocked: waiting", "recovery: backing up", "recovery: rotating",
                                "recovery: cleared live obstacles", "recovery: replanning"}) {
    bool seen = false;
    for (const auto& t : texts) seen = seen || t.rfind(behaviour, 0) == 0;
    EXPECT_TRUE(seen) << "~status never said \"" << behaviour << "\"";
  }
}

TEST_F(ControllerNode, PlanTopicIsFollowedToSuccess) {
  world_->setPose(core::Pose2(0.0, 0.0, 0.0));
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    statuses_.clear();
  }
  ASSERT_TRUE(waitFor([] { return plan_pub_.getNumSubscribers() > 0; }, 10.0));
  nav_msgs::Path path;
  path.header.frame_id = "map";
  path.header.stamp = ros::Time::now();
  for (int i = 0; i <= 10; ++i) {
    geometry_msgs::PoseStamped p;
    p.header = path.header;
    p.pose = conv::toPoseMsg(core::Pose2(0.15 * i, -0.1 * i, i == 10 ? -M_PI / 2 : 0.0));
    path.poses.push_back(p);
  }
  plan_pub_.publish(path);
  ASSERT_TRUE(waitFor(
      [] {
        std::lock_guard<std::mutex> lock(status_mutex_);
        return !statuses_.empty() &&
               statuses_.back().status == actionlib_msgs::GoalStatus::SUCCEEDED;
      },
      60.0));
  const core::Pose2 p = world_->pose();
  EXPECT_LT(std::hypot(p.x - 1.5, p.y + 1.0), 0.10);
  EXPECT_LT(std::abs(core::normalizeAngle(p.yaw + M_PI / 2)), 5.0 * M_PI / 180.0);
}

TEST_F(ControllerNode, EmptyPlanIsRefusedAndTheRobotStaysPut) {
  nav_msgs::Path empty;
  empty.header.frame_id = "map";
  world_->clearCommands();
  plan_pub_.publish(empty);
  ros::WallDuration(0.5).sleep();
  EXPECT_TRUE(world_->commands().empty()) << "an idle controller publishes nothing";
}

TEST_F(ControllerNode, UnstableGainsRefuseToStart) {
  EXPECT_FALSE(ros::service::exists("bad_controller/status", false));
  ros::master::V_TopicInfo topics;
  ASSERT_TRUE(ros::master::getTopics(topics));
  for (const auto& t : topics) EXPECT_NE(t.name, "/bad_move_base/status") << "it started";
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "controller_node_test");
  return RUN_ALL_TESTS();
}
