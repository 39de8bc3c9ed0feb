// Slam3d (see slam3d.test) on 3D scans replayed from a bag, in lock step (the next cloud after
// the pose of the last one arrived; every wait has a deadline):
//  1. a synthetic box room (box_world3.hpp: walls, floor, ceiling, a cabinet 1 m high, a pillar,
//     a table top at 1.8 m) scanned by a 16-ring lidar mounted 0.6 m above base_link along a
//     drive of 12 scans, written as a PointCloud2 bag at test time and replayed: the pose
//     follows the drive, map_points is 3D and keeps the eps_D rule, obstacle_points is the
//     z = 0 slice of what stands between min_height and max_height (the cabinet and the pillar,
//     not the table top), and the Planner, whose sites are the slice, plans round the cabinet;
//  2. when ../shared/datasets/balm-realworld exists, its first scans through a second Slam3d
//     give exactly the poses of core::Mapper3d on the same points (the nodelet adds nothing),
//     and agree with the dataset's own poses;
//  3. a Slam3d with max_height below min_height does not start (no services).

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/GetPlan.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>
#include <sparse_nav/SaveMap.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "box_world3.hpp"
#include "sparse_nav/core/slam3d/mapper3d.hpp"
#include "sparse_nav/io/pcd.hpp"
#include "sparse_nav/io/tum.hpp"
#include "sparse_nav/ros/cloud3_conversions.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "wait_for.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;
using test::waitFor;

box3::World boxWorld() {
  box3::World w;
  w.room = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(12, 8, 3)};
  w.solids.push_back({Eigen::Vector3d(5, 2.5, 0), Eigen::Vector3d(6.5, 5.5, 1.0)});  // cabinet
  w.solids.push_back({Eigen::Vector3d(8, 5.5, 0), Eigen::Vector3d(8.6, 6.1, 3.0)});  // pillar
  w.solids.push_back({Eigen::Vector3d(2, 5, 1.8), Eigen::Vector3d(3.5, 6.5, 1.9)});  // table top
  return w;
}

constexpr int kScans = 12;

/// The drive: from standstill, 0.05 m more per scan up to 0.22 m per scan (0.44 m/s at 2 Hz),
/// turning 0.09 rad per metre. (A jump from standstill to 0.22 m in one scan, against the
/// zero-velocity prediction, is registered 0.10 m short and caught up at the next scan.)
Eigen::Isometry3d worldFromBase(int i) {
  double s = 0.0;  // distance driven
  for (int k = 1; k <= i; ++k) s += std::min(0.05 * k, 0.22);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(2.0 + s, 2.0 - 0.2 * s, 0.0);
  t.linear() = Eigen::AngleAxisd(0.1 + 0.09 * s, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

Eigen::Isometry3d baseFromLidar() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(0.1, 0.0, 0.6);
  return t;
}

/// Latest messages of one Slam3d.
class Slam3dListener {
 public:
  explicit Slam3dListener(const std::string& ns) {
    ros::NodeHandle nh(ns);
    pose_sub_ = nh.subscribe("pose", 50, &Slam3dListener::onPose, this);
    map_sub_ = nh.subscribe("map_points", 1, &Slam3dListener::onMap, this);
    slice_sub_ = nh.subscribe("obstacle_points", 1, &Slam3dListener::onSlice, this);
  }
  /// Connected to the Slam3d's publishers (a pose published before would be missed).
  bool connected() const {
    return pose_sub_.getNumPublishers() > 0 && map_sub_.getNumPublishers() > 0 &&
           slice_sub_.getNumPublishers() > 0;
  }
  bool hasPoseAt(const ros::Time& stamp) {
    std::lock_guard<std::mutex> lock(mutex_);
    return pose_ && pose_->header.stamp == stamp;
  }
  Eigen::Isometry3d pose() {
    std::lock_guard<std::mutex> lock(mutex_);
    geometry_msgs::Transform t;
    t.translation.x = pose_->pose.pose.position.x;
    t.translation.y = pose_->pose.pose.position.y;
    t.translation.z = pose_->pose.pose.position.z;
    t.rotation = pose_->pose.pose.orientation;
    return conv::fromTransformMsg3(t);
  }
  /// A map of `points` points and a slice have arrived.
  bool mapOfSize(std::size_t points) {
    std::lock_guard<std::mutex> lock(mutex_);
    return map_ && slice_ && static_cast<std::size_t>(map_->width) * map_->height == points &&
           slice_->header.stamp == map_->header.stamp;
  }
  sensor_msgs::PointCloud2 map() {
    std::lock_guard<std::mutex> lock(mutex_);
    return *map_;
  }
  sensor_msgs::PointCloud2 slice() {
    std::lock_guard<std::mutex> lock(mutex_);
    return *slice_;
  }

 private:
  void onPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    pose_ = m;
  }
  void onMap(const sensor_msgs::PointCloud2::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    map_ = m;
  }
  void onSlice(const sensor_msgs::PointCloud2::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    slice_ = m;
  }
  std::mutex mutex_;
  geometry_msgs::PoseWithCovarianceStamped::ConstPtr pose_;
  sensor_msgs::PointCloud2::ConstPtr map_, slice_;
  ros::Subscriber pose_sub_, map_sub_, slice_sub_;
};

/// Publishes every cloud of the bag on `topic`, each after the pose of the one before arrived.
/// Returns the poses that arrived within the deadline, one per cloud until the first missing.
std::vector<Eigen::Isometry3d> replay(const std::string& bag_path, const std::string& topic,
                                      Slam3dListener& listener) {
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<sensor_msgs::PointCloud2>(topic, 2);
  EXPECT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0; }, 20.0)) << topic;
  EXPECT_TRUE(waitFor([&] { return listener.connected(); }, 20.0)) << "Slam3d outputs";
  rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
  rosbag::View view(bag);
  std::vector<Eigen::Isometry3d> poses;
  for (const rosbag::MessageInstance& m : view) {
    const sensor_msgs::PointCloud2::ConstPtr cloud = m.instantiate<sensor_msgs::PointCloud2>();
    if (!cloud) continue;
    pub.publish(cloud);
    if (!waitFor([&] { return listener.hasPoseAt(cloud->header.stamp); }, 30.0)) break;
    poses.push_back(listener.pose());
  }
  return poses;
}

std::string tempBag(const char* name) {
  return (std::filesystem::temp_directory_path() /
          (std::string(name) + "_" + std::to_string(getpid()) + ".bag"))
      .string();
}

double rotationDeg(const Eigen::Isometry3d& a) {
  return Eigen::AngleAxisd(a.rotation()).angle() * 180.0 / M_PI;
}

/// Distance in 2D from p to the footprint of a box (0 inside).
double footprintDistance(const Eigen::Vector2d& p, const box3::Box& b) {
  const double dx = std::max({b.lo.x() - p.x(), 0.0, p.x() - b.hi.x()});
  const double dy = std::max({b.lo.y() - p.y(), 0.0, p.y() - b.hi.y()});
  return std::hypot(dx, dy);
}

/// Distance in 2D from p to the nearest vertical surface of the world (room walls, the
/// cabinet's and the pillar's sides).
double distanceToWalls(const Eigen::Vector2d& p, const box3::World& w) {
  const box3::Box& r = w.room;
  double d = std::min({std::abs(p.x() - r.lo.x()), std::abs(p.x() - r.hi.x()),
                       std::abs(p.y() - r.lo.y()), std::abs(p.y() - r.hi.y())});
  for (int k = 0; k < 2; ++k) {  // cabinet and pillar: the boundary of the footprint
    const box3::Box& b = w.solids[k];
    const double out = footprintDistance(p, b);
    const double in =
        std::min({p.x() - b.lo.x(), b.hi.x() - p.x(), p.y() - b.lo.y(), b.hi.y() - p.y()});
    d = std::min(d, out > 0.0 ? out : in);
  }
  return d;
}

/// The box room's clouds (lidar frame, 0.5 s apart from now) as a bag at `path`.
void writeBoxBag(const box3::World& world, const std::string& path) {
  const ros::Time t0 = ros::Time::now();
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  for (int i = 0; i < kScans; ++i) {
    sensor_msgs::PointCloud2 cloud;
    conv::toPointCloud2Xyz(
        box3::scan(world, box3::Lidar(), worldFromBase(i) * baseFromLidar(), 100 + i), cloud);
    cloud.header.frame_id = "lidar";
    cloud.header.stamp = t0 + ros::Duration(0.5 * i);
    bag.write("cloud", cloud.header.stamp, cloud);
  }
}

/// The Planner plans on the slice: from `start` (map frame) to behind the cabinet, round it.
void expectPlanRoundTheCabinet(const box3::World& world, const Eigen::Isometry3d& map_from_world,
                               const Eigen::Isometry3d& start) {
  nav_msgs::GetPlan plan;
  plan.request.start.header.frame_id = "map";
  plan.request.start.pose = conv::toPoseMsg3(start);
  plan.request.goal.header.frame_id = "map";
  Eigen::Isometry3d goal = Eigen::Isometry3d::Identity();
  goal.translation() = Eigen::Vector3d(7.5, 4.0, 0.0);
  plan.request.goal.pose = conv::toPoseMsg3(map_from_world * goal);
  ASSERT_TRUE(ros::service::waitForService("make_plan", ros::Duration(20.0)));
  bool planned = false;
  // The graph is rebuilt on the planner's timer after the slice arrived.
  waitFor(
      [&] {
        planned = ros::service::call("make_plan", plan) && plan.response.plan.poses.size() >= 2;
        return planned;
      },
      10.0, 0.2);
  ASSERT_TRUE(planned) << "no plan on the obstacle slice";
  const auto& plan_poses = plan.response.plan.poses;
  for (std::size_t i = 1; i < plan_poses.size(); ++i) {
    const Eigen::Vector3d a(plan_poses[i - 1].pose.position.x, plan_poses[i - 1].pose.position.y,
                            0.0);
    const Eigen::Vector3d b(plan_poses[i].pose.position.x, plan_poses[i].pose.position.y, 0.0);
    for (double s = 0.0; s <= 1.0; s += 0.02) {
      const Eigen::Vector2d w = (map_from_world.inverse() * (a + s * (b - a))).head<2>();
      ASSERT_GT(footprintDistance(w, world.solids[0]), 0.2)
          << "through the cabinet at " << w.transpose();
    }
  }
}

TEST(Slam3d, MapsABoxRoomAndPlansOnTheSlice) {
  const box3::World world = boxWorld();
  tf2_ros::StaticTransformBroadcaster static_tf;
  geometry_msgs::TransformStamped mount;
  mount.header.frame_id = "base_link";
  mount.header.stamp = ros::Time::now();
  mount.child_frame_id = "lidar";
  mount.transform = conv::toTransformMsg3(baseFromLidar());
  static_tf.sendTransform(mount);

  // The bag, made here: the clouds in the lidar frame, stamped 0.5 s apart.
  const std::string bag_path = tempBag("sparse_nav_slam3d_box");
  writeBoxBag(world, bag_path);
  Slam3dListener listener("");
  const std::vector<Eigen::Isometry3d> poses = replay(bag_path, "cloud", listener);
  ASSERT_EQ(poses.size(), static_cast<std::size_t>(kScans)) << "every cloud gets its pose";
  std::filesystem::remove(bag_path);

  // The map frame is the first base pose: map <- base_i = (world <- base_0)^-1 world <- base_i.
  const Eigen::Isometry3d map_from_world = worldFromBase(0).inverse();
  for (int i = 0; i < kScans; ++i) {
    const Eigen::Isometry3d error = (map_from_world * worldFromBase(i)).inverse() * poses[i];
    EXPECT_LT(error.translation().norm(), 0.05)
        << "scan " << i << ": " << error.translation().transpose();
    EXPECT_LT(rotationDeg(error), 1.0) << "scan " << i;
  }
  const Eigen::Isometry3d truth = map_from_world * worldFromBase(kScans - 1);

  // ~save_map says how many points the map has; the latched map_points catches up with it
  // within a map_publish_period (0.2 s).
  sparse_nav::SaveMap save;
  save.request.path = (std::filesystem::temp_directory_path() /
                       ("sparse_nav_slam3d_save_" + std::to_string(getpid())))
                          .string();
  ASSERT_TRUE(ros::service::call("slam3d/save_map", save));
  ASSERT_TRUE(save.response.success) << save.response.message;
  EXPECT_GT(std::filesystem::file_size(save.request.path + "/map.pcd"), 1000u);
  EXPECT_EQ(io::readTum3(save.request.path + "/trajectory.tum").size(),
            static_cast<std::size_t>(kScans));
  const io::PcdCloud saved = io::readPcd(save.request.path + "/map.pcd");
  std::filesystem::remove_all(save.request.path);
  ASSERT_TRUE(waitFor([&] { return listener.mapOfSize(saved.points.size()); }, 10.0))
      << save.response.message;
  std::vector<Eigen::Vector3d> map;
  ASSERT_TRUE(conv::fromPointCloud2Xyz(listener.map(), map));
  EXPECT_EQ(listener.map().header.frame_id, "map");
  ASSERT_GT(map.size(), 500u);
  double z_min = 1e9, z_max = -1e9;
  for (const auto& p : map) {
    z_min = std::min(z_min, p.z());
    z_max = std::max(z_max, p.z());
  }
  EXPECT_LT(z_min, 0.1) << "the floor is mapped";
  EXPECT_GT(z_max, 2.5) << "the walls are mapped high up (the top ring, +10.7 deg, reaches 2.7 m)";
  for (std::size_t i = 0; i < map.size(); ++i)  // eps_D = 0.2 m exactly (float32 rounding)
    for (std::size_t j = i + 1; j < map.size(); ++j)
      ASSERT_GE((map[i] - map[j]).norm(), 0.2 - 1e-5) << i << " " << j;

  std::vector<Eigen::Vector3d> slice;
  ASSERT_TRUE(conv::fromPointCloud2Xyz(listener.slice(), slice));
  ASSERT_GT(slice.size(), 50u);
  std::size_t on_cabinet = 0, on_pillar = 0;
  for (const auto& p : slice) {
    ASSERT_EQ(p.z(), 0.0);
    const Eigen::Vector2d w = (map_from_world.inverse() * p).head<2>();
    EXPECT_LT(distanceToWalls(w, world), 0.1)
        << "slice point " << w.transpose() << " (map " << p.transpose() << ")";
    EXPECT_GT(footprintDistance(w, world.solids[2]), 0.0)
        << "the table top (1.8 m) is above max_height: " << w.transpose();
    on_cabinet += footprintDistance(w, world.solids[0]) < 0.1 ? 1 : 0;
    on_pillar += footprintDistance(w, world.solids[1]) < 0.1 ? 1 : 0;
  }
  std::size_t pillar_3d = 0;
  for (const auto& p : map)
    pillar_3d += footprintDistance((map_from_world.inverse() * p).head<2>(), world.solids[1]) < 0.1;
  EXPECT_GE(on_cabinet, 10u);
  EXPECT_GE(on_pillar, 2u) << pillar_3d << " map points on the pillar";
  for (std::size_t i = 0; i < slice.size(); ++i)
    for (std::size_t j = i + 1; j < slice.size(); ++j)
      ASSERT_GE((slice[i] - slice[j]).norm(), 0.2 - 1e-5);

  expectPlanRoundTheCabinet(world, map_from_world, truth);
}

TEST(Slam3d, RealBalmScansGiveTheCorePoses) {
  const std::string dir = "../shared/datasets/balm-realworld";
  const std::string abs_dir = std::string(SPARSE_NAV_SOURCE_DIR) + "/" + dir;
  if (!std::filesystem::exists(abs_dir + "/poses.tum")) GTEST_SKIP() << abs_dir << " not present";
  constexpr int kBalmScans = 8;
  const std::vector<io::StampedPose3> reference = io::readTum3(abs_dir + "/poses.tum");
  core::Mapper3d core_mapper;  // the defaults, as the nodelet without parameters
  std::vector<Eigen::Isometry3d> core_poses;
  const std::string bag_path = tempBag("sparse_nav_slam3d_balm");
  {
    rosbag::Bag bag(bag_path, rosbag::bagmode::Write);
    for (int i = 0; i < kBalmScans; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "/scan_%03d.pcd", i);
      const io::PcdCloud pcd = io::readPcd(abs_dir + name);
      std::vector<Eigen::Vector3f> finite;
      std::vector<Eigen::Vector3d> points;
      for (const auto& p : pcd.points)
        if (p.allFinite()) {
          finite.push_back(p);
          points.push_back(p.cast<double>());
        }
      core_poses.push_back(core_mapper.addScan(points).pose);
      sensor_msgs::PointCloud2 cloud;
      conv::toPointCloud2Xyz(finite, cloud);
      cloud.header.frame_id = "balm_lidar";
      cloud.header.stamp = conv::toRosTime(reference[i].stamp);
      bag.write("/balm/cloud", cloud.header.stamp, cloud);
    }
  }
  Slam3dListener listener("balm");
  ASSERT_EQ(replay(bag_path, "/balm/cloud", listener).size(), static_cast<std::size_t>(kBalmScans));
  std::filesystem::remove(bag_path);
  const Eigen::Isometry3d nodelet = listener.pose();
  // The nodelet is the core: the same float32 points in, the same pose out (the pose message
  // holds a quaternion, hence not bit-exact).
  EXPECT_LT((nodelet.translation() - core_poses.back().translation()).norm(), 1e-9);
  EXPECT_LT(rotationDeg(core_poses.back().inverse() * nodelet), 1e-6);
  // And it tracks: against the dataset's lidar-inertial poses (not surveyed truth).
  const Eigen::Isometry3d ref = reference[0].pose.inverse() * reference[kBalmScans - 1].pose;
  const Eigen::Isometry3d error = ref.inverse() * nodelet;
  EXPECT_LT(error.translation().norm(), 0.1) << error.translation().transpose();
  EXPECT_LT(rotationDeg(error), 1.0);
}

TEST(Slam3d, BadParametersRefuseToStart) {
  ASSERT_TRUE(ros::service::waitForService("slam3d/reset", ros::Duration(20.0)));
  // Loaded by the same manager before the test started; a started one would have its services.
  EXPECT_FALSE(ros::service::exists("bad_slam3d/reset", false));
  EXPECT_FALSE(ros::service::exists("bad_slam3d/save_map", false));
}

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "slam3d_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  ros::shutdown();
  return result;
}
