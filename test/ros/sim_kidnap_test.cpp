// The kidnapped robot (sim_kidnap.test): Simulator + LaserBridge + Slam (localization on the
// flat's map) + Planner + Controller. The robot is teleported far from where the Slam believes it
// is; the Slam's `pose` must come back onto the simulator's ground truth within 10 s of sim time,
// by itself and after ~relocalize, and a go_to_place Fridge must then succeed. Waits are on
// conditions with deadlines.
#include <actionlib_msgs/GoalStatus.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sparse_nav/GoToPlace.h>
#include <sparse_nav/Relocalize.h>
#include <std_msgs/UInt32.h>

#include <cmath>
#include <mutex>

#include "sparse_nav/ros/conversions.hpp"
#include "wait_for.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;
using test::waitFor;

const core::Pose2 kFridge(6.25, 3.6, 1.57);  // config/places.yaml

class SimKidnap : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    spinner_ = new ros::AsyncSpinner(2);
    spinner_->start();
    ros::NodeHandle nh;
    truth_sub_ = nh.subscribe("ground_truth", 10, &SimKidnap::onTruth);
    pose_sub_ = nh.subscribe("pose", 10, &SimKidnap::onPose);
    status_sub_ = nh.subscribe("controller/status", 10, &SimKidnap::onStatus);
    collisions_sub_ = nh.subscribe("collisions", 10, &SimKidnap::onCollisions);
    teleport_pub_ =
        new ros::Publisher(nh.advertise<geometry_msgs::PoseStamped>("simulator/teleport", 1));
    ASSERT_TRUE(ros::service::waitForService("planner/go_to_place", ros::Duration(60.0)));
    ASSERT_TRUE(ros::service::waitForService("slam/relocalize", ros::Duration(60.0)));
    ASSERT_TRUE(waitFor([] { return tracking(0.2); }, 60.0)) << "not localized at the start";
    ASSERT_TRUE(waitFor([] { return teleport_pub_->getNumSubscribers() > 0; }, 30.0));
    ros::WallDuration(3.0).sleep();  // the planner's graph of the loaded map
  }
  static void TearDownTestSuite() {
    delete teleport_pub_;
    spinner_->stop();
    delete spinner_;
  }
  static void onTruth(const nav_msgs::Odometry::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    truth_ = conv::fromPoseMsg(m->pose.pose);
  }
  static void onPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    pose_ = conv::fromPoseMsg(m->pose.pose);
    ++poses_;
  }
  static void onStatus(const actionlib_msgs::GoalStatus::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    status_ = *m;
    ++statuses_;
  }
  static void onCollisions(const std_msgs::UInt32::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    collisions_ = m->data;
  }
  /// The Slam's latest pose is within `xy` m (and 0.1 rad) of the ground truth.
  static bool tracking(double xy) {
    std::lock_guard<std::mutex> lock(mutex_);
    return poses_ > 0 && std::hypot(pose_.x - truth_.x, pose_.y - truth_.y) < xy &&
           std::abs(core::normalizeAngle(pose_.yaw - truth_.yaw)) < 0.1;
  }
  static core::Pose2 truth() {
    std::lock_guard<std::mutex> lock(mutex_);
    return truth_;
  }
  /// Carries the robot to `to`; true once the ground truth says it is there.
  static bool teleport(const core::Pose2& to) {
    geometry_msgs::PoseStamped m;
    m.header.frame_id = "map";
    m.pose = conv::toPoseMsg(to);
    teleport_pub_->publish(m);
    return waitFor(
        [&] {
          const core::Pose2 t = truth();
          return std::hypot(t.x - to.x, t.y - to.y) < 0.05;
        },
        10.0);
  }
  /// Sim seconds until the Slam's pose is back on the truth (<= 0.2 m); -1 after `limit` s.
  static double secondsToRelocalize(double limit) {
    const ros::Time start = ros::Time::now();
    const bool ok = waitFor([] { return tracking(0.2); }, limit);  // wall; sim runs faster
    const double sim = (ros::Time::now() - start).toSec();
    return ok && sim <= limit ? sim : -1.0;
  }
  static void goToFridge() {
    int before = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      before = statuses_;
    }
    GoToPlace srv;
    srv.request.place = "Fridge";
    ASSERT_TRUE(ros::service::call("planner/go_to_place", srv));
    ASSERT_TRUE(srv.response.success) << srv.response.message;
    ASSERT_TRUE(waitFor(
        [&] {
          std::lock_guard<std::mutex> lock(mutex_);
          return statuses_ > before && status_.status != actionlib_msgs::GoalStatus::ACTIVE;
        },
        120.0));
    std::lock_guard<std::mutex> lock(mutex_);
    EXPECT_EQ(status_.status, actionlib_msgs::GoalStatus::SUCCEEDED) << status_.text;
    EXPECT_LT(std::hypot(truth_.x - kFridge.x, truth_.y - kFridge.y), 0.1);
    EXPECT_EQ(collisions_, 0u);
  }

  static ros::AsyncSpinner* spinner_;
  static ros::Publisher* teleport_pub_;
  static ros::Subscriber truth_sub_, pose_sub_, status_sub_, collisions_sub_;
  static std::mutex mutex_;
  static core::Pose2 truth_, pose_;
  static int poses_, statuses_;
  static actionlib_msgs::GoalStatus status_;
  static std::uint32_t collisions_;
};

ros::AsyncSpinner* SimKidnap::spinner_ = nullptr;
ros::Publisher* SimKidnap::teleport_pub_ = nullptr;
ros::Subscriber SimKidnap::truth_sub_, SimKidnap::pose_sub_, SimKidnap::status_sub_,
    SimKidnap::collisions_sub_;
std::mutex SimKidnap::mutex_;
core::Pose2 SimKidnap::truth_, SimKidnap::pose_;
int SimKidnap::poses_ = 0, SimKidnap::statuses_ = 0;
actionlib_msgs::GoalStatus SimKidnap::status_;
std::uint32_t SimKidnap::collisions_ = 0;

TEST_F(SimKidnap, CarriedAwayItFindsItselfThenReachesTheFridge) {
  const core::Pose2 start = truth();
  const core::Pose2 to(5.2, 2.6, -1.2);  // the kitchen side, facing away
  ASSERT_GT(std::hypot(to.x - start.x, to.y - start.y), 4.5);
  ASSERT_TRUE(teleport(to)) << "the simulator did not teleport the robot";
  ASSERT_FALSE(tracking(0.5)) << "the Slam did not notice: the test would prove nothing";
  const double s = secondsToRelocalize(10.0);
  EXPECT_GE(s, 0.0) << "not relocalized within 10 s of sim time";
  std::printf("relocalized by itself after %.1f s (sim)\n", s);
  goToFridge();
}

TEST_F(SimKidnap, RelocalizeServiceFindsACarriedRobot) {
  const core::Pose2 to(1.2, 3.2, 0.4);  // the living room, from the kitchen
  ASSERT_TRUE(teleport(to));
  Relocalize srv;  // no hint: the whole map
  ASSERT_TRUE(ros::service::call("slam/relocalize", srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  const double s = secondsToRelocalize(10.0);
  EXPECT_GE(s, 0.0) << "not relocalized within 10 s of sim time after ~relocalize";
  std::printf("relocalized after ~relocalize in %.1f s (sim)\n", s);
  goToFridge();
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_kidnap_test");
  ros::NodeHandle nh;  // starts the node before the suite's handles
  return RUN_ALL_TESTS();
}
