// The kidnapped robot (sim_kidnap.test): Simulator + LaserBridge + Slam (localization on the
// flat's map) + Planner + Controller. The robot is teleported far from where the Slam believes it
// is; the Slam's `pose` must come back onto the simulator's ground truth within 10 s of sim time,
// by itself and after ~relocalize, and a go_to_place Fridge must then succeed. Waits are on
// conditions with deadlines.
#include <actionlib_msgs/GoalStatus.h>
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sparse_nav/GoToPlace.h>
#include <sparse_nav/Relocalize.h>

#include <cmath>

#include "sparse_nav/ros/conversions.hpp"
#include "stack_watch.hpp"
#include "wait_for.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;
using test::kFridge;
using test::StackWatch;
using test::waitFor;

class SimKidnap : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    spinner_ = new ros::AsyncSpinner(2);
    spinner_->start();
    ros::NodeHandle nh;
    watch_ = new StackWatch;
    watch_->start(nh);
    teleport_pub_ =
        new ros::Publisher(nh.advertise<geometry_msgs::PoseStamped>("simulator/teleport", 1));
    ASSERT_TRUE(ros::service::waitForService("planner/go_to_place", ros::Duration(60.0)));
    ASSERT_TRUE(ros::service::waitForService("slam/relocalize", ros::Duration(60.0)));
    ASSERT_TRUE(waitFor([] { return watch_->tracking(0.2); }, 60.0))
        << "not localized at the start";
    ASSERT_TRUE(waitFor([] { return teleport_pub_->getNumSubscribers() > 0; }, 30.0));
    // The Planner builds its graph once Slam published the loaded map.
    ASSERT_TRUE(waitFor([] { return watch_->havePlannerGraph(); }, 60.0)) << "no planner graph";
  }
  static void TearDownTestSuite() {
    delete teleport_pub_;
    watch_->shutdown();
    spinner_->stop();
    delete spinner_;
    delete watch_;
  }
  /// Carries the robot to `to`; true once the ground truth says it is there.
  static bool teleport(const core::Pose2& to) {
    geometry_msgs::PoseStamped m;
    m.header.frame_id = "map";
    m.pose = conv::toPoseMsg(to);
    teleport_pub_->publish(m);
    return waitFor(
        [&] {
          const core::Pose2 t = watch_->truth();
          return std::hypot(t.x - to.x, t.y - to.y) < 0.05;
        },
        10.0);
  }
  /// Sim seconds until the Slam's pose is back on the truth (<= 0.2 m); -1 after `limit` s.
  static double secondsToRelocalize(double limit) {
    const ros::Time start = ros::Time::now();
    const bool ok = waitFor([] { return watch_->tracking(0.2); }, limit);  // wall; sim is faster
    const double sim = (ros::Time::now() - start).toSec();
    return ok && sim <= limit ? sim : -1.0;
  }
  static void goToFridge() {
    const int before = watch_->statuses();
    GoToPlace srv;
    srv.request.place = "Fridge";
    ASSERT_TRUE(ros::service::call("planner/go_to_place", srv));
    ASSERT_TRUE(srv.response.success) << srv.response.message;
    const auto status = watch_->waitForGoalEnd(before, 120.0);
    ASSERT_TRUE(status) << "the controller did not finish";
    EXPECT_EQ(status->status, actionlib_msgs::GoalStatus::SUCCEEDED) << status->text;
    const core::Pose2 at = watch_->truth();
    EXPECT_LT(std::hypot(at.x - kFridge.x, at.y - kFridge.y), 0.1);
    EXPECT_EQ(watch_->collisions(), 0u);
  }

  static ros::AsyncSpinner* spinner_;
  static ros::Publisher* teleport_pub_;
  static StackWatch* watch_;
};

ros::AsyncSpinner* SimKidnap::spinner_ = nullptr;
ros::Publisher* SimKidnap::teleport_pub_ = nullptr;
StackWatch* SimKidnap::watch_ = nullptr;

TEST_F(SimKidnap, CarriedAwayItFindsItselfThenReachesTheFridge) {
  const core::Pose2 start = watch_->truth();
  const core::Pose2 to(5.2, 2.6, -1.2);  // the kitchen side, facing away
  ASSERT_GT(std::hypot(to.x - start.x, to.y - start.y), 4.5);
  ASSERT_TRUE(teleport(to)) << "the simulator did not teleport the robot";
  ASSERT_FALSE(watch_->tracking(0.5)) << "the Slam did not notice: the test would prove nothing";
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
