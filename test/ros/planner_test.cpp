// The Planner nodelet (planner.test) on a two-room map this test publishes as a latched
// OccupancyGrid: 30 x 15 m, a dividing wall at x = 5 m with a 1 m door (y 2..3 m), so a 5 x 15 m
// room and a 25 x 15 m hall, 0.05 m cells, and a static tf map -> base_link with the robot at
// (1, 1). Every wait is on a condition with a deadline.
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/GetPlan.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <sparse_nav/GoToPlace.h>
#include <sparse_nav/SavePlace.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "sparse_nav/io/places.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "wait_for.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;

constexpr double kRes = 0.05;
constexpr int kW = 600, kH = 300;  // 30 x 15 m
constexpr double kRadius = 0.3;    // planner.test's robot_radius

bool isWall(int x, int y) {
  if (x == 0 || y == 0 || x == kW - 1 || y == kH - 1) return true;
  const double cy = (y + 0.5) * kRes;
  return x == 100 && !(cy > 2.0 && cy < 3.0);  // the dividing wall and its door
}

nav_msgs::OccupancyGrid twoRooms() {
  nav_msgs::OccupancyGrid g;
  g.header.frame_id = "map";
  g.header.stamp = ros::Time::now();
  g.info.resolution = kRes;
  g.info.width = kW;
  g.info.height = kH;
  g.info.origin.orientation.w = 1.0;
  g.data.resize(kW * kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) g.data[y * kW + x] = isWall(x, y) ? 100 : 0;
  return g;
}

/// Smallest distance from the path (sampled every 1 cm) to a wall cell centre, the planner's
/// sites on this map.
double pathClearance(const nav_msgs::Path& path) {
  std::vector<Eigen::Vector2d> walls;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if (isWall(x, y)) walls.emplace_back((x + 0.5) * kRes, (y + 0.5) * kRes);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < path.poses.size(); ++i) {
    const Eigen::Vector2d a(path.poses[i].pose.position.x, path.poses[i].pose.position.y);
    const Eigen::Vector2d b(path.poses[i + 1].pose.position.x, path.poses[i + 1].pose.position.y);
    const int steps = std::max(1, static_cast<int>((b - a).norm() / 0.01));
    for (int s = 0; s <= steps; ++s) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(s) / steps);
      for (const auto& w : walls) best = std::min(best, (p - w).norm());
    }
  }
  return best;
}

geometry_msgs::PoseStamped poseStamped(double x, double y, double yaw,
                                       const std::string& frame = "map") {
  geometry_msgs::PoseStamped p;
  p.header.frame_id = frame;
  p.header.stamp = ros::Time::now();
  p.pose = conv::toPoseMsg(core::Pose2(x, y, yaw));
  return p;
}

using test::waitFor;

class PlannerNode : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    nh_ = new ros::NodeHandle;
    spinner_ = new ros::AsyncSpinner(2);
    spinner_->start();
    map_pub_ = nh_->advertise<nav_msgs::OccupancyGrid>("map", 1, true);
    map_pub_.publish(twoRooms());
    tf_ = new tf2_ros::StaticTransformBroadcaster;
    geometry_msgs::TransformStamped t;
    t.header.stamp = ros::Time::now();
    t.header.frame_id = "map";
    t.child_frame_id = "base_link";
    t.transform = conv::toTransformMsg(core::Pose2(1.0, 1.0, 0.0));
    tf_->sendTransform(t);
    plan_sub_ = nh_->subscribe("plan", 10, &PlannerNode::onPlan);
    graph_sub_ = nh_->subscribe("planner/graph", 10, &PlannerNode::onGraph);
    goal_pub_ = nh_->advertise<geometry_msgs::PoseStamped>("move_base_simple/goal", 1);
    ASSERT_TRUE(ros::service::waitForService("make_plan", ros::Duration(30.0)));
    // The graph is built on the planner's timer once the map arrived: wait for a first plan.
    ASSERT_TRUE(waitFor([] { return !makePlan(poseStamped(8.5, 3.5, 0.0)).poses.empty(); }, 30.0))
        << "the planner never produced a plan on the two-room map";
  }
  static void TearDownTestSuite() {
    spinner_->stop();
    delete tf_;
    delete spinner_;
    delete nh_;
  }

  static void onPlan(const nav_msgs::Path::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    plans_.push_back(*m);
  }
  static void onGraph(const visualization_msgs::MarkerArray::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& marker : m->markers)
      if (!marker.points.empty()) marker_namespaces_.insert(marker.ns);
  }

  static nav_msgs::Path makePlan(const geometry_msgs::PoseStamped& goal,
                                 const geometry_msgs::PoseStamped* start = nullptr) {
    nav_msgs::GetPlan srv;
    if (start) srv.request.start = *start;  // else an empty frame: from the robot's pose
    srv.request.goal = goal;
    EXPECT_TRUE(ros::service::call("make_plan", srv));
    return srv.response.plan;
  }

  static ros::NodeHandle* nh_;
  static ros::AsyncSpinner* spinner_;
  static tf2_ros::StaticTransformBroadcaster* tf_;
  static ros::Publisher map_pub_, goal_pub_;
  static ros::Subscriber plan_sub_, graph_sub_;
  static std::mutex mutex_;
  static std::vector<nav_msgs::Path> plans_;
  static std::set<std::string> marker_namespaces_;
};

ros::NodeHandle* PlannerNode::nh_ = nullptr;
ros::AsyncSpinner* PlannerNode::spinner_ = nullptr;
tf2_ros::StaticTransformBroadcaster* PlannerNode::tf_ = nullptr;
ros::Publisher PlannerNode::map_pub_, PlannerNode::goal_pub_;
ros::Subscriber PlannerNode::plan_sub_, PlannerNode::graph_sub_;
std::mutex PlannerNode::mutex_;
std::vector<nav_msgs::Path> PlannerNode::plans_;
std::set<std::string> PlannerNode::marker_namespaces_;

TEST_F(PlannerNode, MakePlanFromRobotPoseThroughTheDoorKeepsClearance) {
  const nav_msgs::Path path = makePlan(poseStamped(8.5, 3.5, 1.0));
  ASSERT_GE(path.poses.size(), 2u);
  EXPECT_EQ(path.header.frame_id, "map");
  EXPECT_NEAR(path.poses.front().pose.position.x, 1.0, 1e-6);
  EXPECT_NEAR(path.poses.front().pose.position.y, 1.0, 1e-6);
  EXPECT_NEAR(path.poses.back().pose.position.x, 8.5, 1e-6);
  EXPECT_NEAR(path.poses.back().pose.position.y, 3.5, 1e-6);
  EXPECT_NEAR(conv::fromPoseMsg(path.poses.back().pose).yaw, 1.0, 1e-6);
  EXPECT_GE(pathClearance(path), kRadius - 1e-3);
  // It must pass through the door (the only gap in the wall at x = 5).
  bool crossed_at_door = false;
  for (std::size_t i = 0; i + 1 < path.poses.size(); ++i) {
    const auto& a = path.poses[i].pose.position;
    const auto& b = path.poses[i + 1].pose.position;
    if ((a.x - 5.0) * (b.x - 5.0) <= 0.0 && a.x != b.x) {
      const double y = a.y + (b.y - a.y) * (5.0 - a.x) / (b.x - a.x);
      crossed_at_door = y > 2.0 + kRadius - 1e-3 && y < 3.0 - kRadius + 1e-3;
    }
  }
  EXPECT_TRUE(crossed_at_door);
}

// (15, 2) and (15, 13) lie in the hall's open floor more than 5 m from every edge of its Voronoi
// graph (the diagonals from its corners and the centre line y = 7.5): make_plan and go_to_place
// join them at that distance (a fixed 5 m join radius used to refuse them).
TEST_F(PlannerNode, GoalsFarFromEveryGraphEdgeArePlanned) {
  const nav_msgs::Path path = makePlan(poseStamped(15.0, 2.0, 0.0));
  ASSERT_GE(path.poses.size(), 3u) << "no plan through the door to the open floor";
  EXPECT_NEAR(path.poses.back().pose.position.x, 15.0, 1e-6);
  EXPECT_NEAR(path.poses.back().pose.position.y, 2.0, 1e-6);
  EXPECT_GE(pathClearance(path), kRadius - 1e-3);
  GoToPlace srv;
  srv.request.place = "OpenFloor";
  ASSERT_TRUE(ros::service::call("planner/go_to_place", srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  ASSERT_GE(srv.response.plan.poses.size(), 3u);
  EXPECT_NEAR(srv.response.plan.poses.back().pose.position.y, 13.0, 1e-6);
  EXPECT_GE(pathClearance(srv.response.plan), kRadius - 1e-3);
}

TEST_F(PlannerNode, MakePlanWithAnExplicitStart) {
  const geometry_msgs::PoseStamped start = poseStamped(2.0, 4.0, 0.0);
  const nav_msgs::Path path = makePlan(poseStamped(3.0, 1.0, 0.0), &start);
  ASSERT_GE(path.poses.size(), 2u);
  EXPECT_NEAR(path.poses.front().pose.position.x, 2.0, 1e-6);
  EXPECT_NEAR(path.poses.front().pose.position.y, 4.0, 1e-6);
}

TEST_F(PlannerNode, BadGoalsGiveAnEmptyPath) {
  EXPECT_TRUE(makePlan(poseStamped(5.0, 4.0, 0.0)).poses.empty()) << "goal inside the wall";
  EXPECT_TRUE(makePlan(poseStamped(0.05, 2.5, 0.0)).poses.empty()) << "goal against the wall";
  EXPECT_TRUE(makePlan(poseStamped(20.0, 20.0, 0.0)).poses.empty()) << "goal outside the map";
  EXPECT_TRUE(makePlan(poseStamped(40.0, 2.0, 0.0)).poses.empty()) << "goal beyond the hall";
  EXPECT_TRUE(makePlan(poseStamped(std::nan(""), 1.0, 0.0)).poses.empty()) << "NaN goal";
  EXPECT_TRUE(makePlan(poseStamped(8.5, 3.5, 0.0, "nowhere")).poses.empty())
      << "goal frame without tf";
  // The planner still works afterwards.
  EXPECT_FALSE(makePlan(poseStamped(8.5, 3.5, 0.0)).poses.empty());
}

TEST_F(PlannerNode, GoToPlace) {
  std::size_t before = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    before = plans_.size();
  }
  GoToPlace srv;
  srv.request.place = "Fridge";
  ASSERT_TRUE(ros::service::call("planner/go_to_place", srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  ASSERT_GE(srv.response.plan.poses.size(), 2u);
  EXPECT_NEAR(srv.response.plan.poses.back().pose.position.x, 8.5, 1e-6);
  EXPECT_NEAR(srv.response.plan.poses.back().pose.position.y, 3.5, 1e-6);
  EXPECT_TRUE(waitFor(
      [&] {
        std::lock_guard<std::mutex> lock(mutex_);
        return plans_.size() > before;
      },
      10.0))
      << "go_to_place did not publish the plan";

  srv.request.place = "Frige";
  ASSERT_TRUE(ros::service::call("planner/go_to_place", srv));
  EXPECT_FALSE(srv.response.success);
  EXPECT_NE(srv.response.message.find("unknown place 'Frige'"), std::string::npos)
      << srv.response.message;
  EXPECT_NE(srv.response.message.find("Fridge"), std::string::npos) << "lists the known places";

  srv.request.place = "InsideWall";
  ASSERT_TRUE(ros::service::call("planner/go_to_place", srv));
  EXPECT_FALSE(srv.response.success);
  EXPECT_NE(srv.response.message.find("goal_in_collision"), std::string::npos)
      << srv.response.message;
}

// planner.test sets places_file to this path.
constexpr char kPlacesFile[] = "/tmp/sparse_nav_planner_test_places.yaml";

TEST_F(PlannerNode, SavePlaceStoresTheRobotPoseAndWritesTheFile) {
  std::remove(kPlacesFile);
  SavePlace save;
  save.request.name = "Here";
  ASSERT_TRUE(ros::service::call("planner/save_place", save));
  ASSERT_TRUE(save.response.success) << save.response.message;
  const io::Places written = io::readPlaces(kPlacesFile);  // throws on a bad file
  ASSERT_EQ(written.count("Here"), 1u);
  EXPECT_NEAR(written.at("Here").x, 1.0, 1e-9);  // the static tf's robot pose
  EXPECT_NEAR(written.at("Here").y, 1.0, 1e-9);
  EXPECT_EQ(written.count("Fridge"), 1u) << "the loaded places are kept";
  GoToPlace go;
  go.request.place = "Here";
  ASSERT_TRUE(ros::service::call("planner/go_to_place", go));
  EXPECT_TRUE(go.response.success) << go.response.message;
  // A bad name is refused and the file is left as it was.
  save.request.name = "my place";
  ASSERT_TRUE(ros::service::call("planner/save_place", save));
  EXPECT_FALSE(save.response.success);
  EXPECT_NE(save.response.message.find("bad place name"), std::string::npos)
      << save.response.message;
  EXPECT_EQ(io::readPlaces(kPlacesFile).size(), written.size());
}

TEST_F(PlannerNode, RvizGoalPublishesAPlan) {
  std::size_t before = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    before = plans_.size();
  }
  ASSERT_TRUE(waitFor([] { return goal_pub_.getNumSubscribers() > 0; }, 10.0));
  goal_pub_.publish(poseStamped(7.0, 1.0, 0.0));
  ASSERT_TRUE(waitFor(
      [&] {
        std::lock_guard<std::mutex> lock(mutex_);
        return plans_.size() > before;
      },
      10.0));
  std::lock_guard<std::mutex> lock(mutex_);
  EXPECT_NEAR(plans_.back().poses.back().pose.position.x, 7.0, 1e-6);
}

TEST_F(PlannerNode, GraphMarkers) {
  EXPECT_TRUE(waitFor(
      [] {
        std::lock_guard<std::mutex> lock(mutex_);
        return marker_namespaces_.count("kept_edges") && marker_namespaces_.count("hull") &&
               marker_namespaces_.count("pruned_edges") && marker_namespaces_.count("connectors");
      },
      10.0));
}

TEST_F(PlannerNode, BadParameterRefusesToStart) {
  // bad_planner has robot_radius -0.3: it must not offer its service (the good one does).
  ros::WallDuration(0.5).sleep();  // both were loaded before the good planner answered
  EXPECT_FALSE(ros::service::exists("bad_planner/go_to_place", false));
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "planner_test");
  return RUN_ALL_TESTS();
}
