// Fault injection, part 2 (fault_injection_io.test: Slam localizing on the demo flat's map, no
// laser, + Planner in one manager). Per fault: what the node answers, that the manager and the
// services are still there, and that the node works again once the fault ends; at the end no
// callback threw (~callback_exceptions 0 for both).
//  - ~save_map into a directory that is removed: a clear error naming the path, then a save
//    works again once the directory is back;
//  - ~save_map to a full disk: a 256 KiB tmpfs when this test may mount one, and the I/O
//    layer's full-disk seam (SPARSE_NAV_TEST_FULL_DISK on the manager) in any case: the answer
//    says "No space left on device", the old file is byte for byte untouched and no temporary
//    file is left; a save works once there is room;
//  - the Planner given an empty map (map_points without points, a 0 x 0 grid): warned, and
//    plans are served by the last good graph;
//  - the Planner given a map of 1 M points: make_plan keeps answering while the graph is built
//    (each call within 2 s), the build is announced and ends (done or refused, logged), and
//    the real map back gives the same plans as before.
#include <gtest/gtest.h>
#include <nav_msgs/GetPlan.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/PointCloud2.h>
#include <sparse_nav/SaveMap.h>
#include <std_msgs/UInt64.h>
#include <sys/mount.h>
#include <sys/stat.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "callback_exceptions.hpp"
#include "sparse_nav/io/atomic_file.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "wait_for.hpp"

namespace sparse_nav {
namespace {

namespace conv = ros_conversions;
namespace fs = std::filesystem;
using test::waitFor;

const char* const kNodes[] = {"slam", "planner"};

class FaultInjectionIo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    spinner_ = new ros::AsyncSpinner(2);
    spinner_->start();
    ros::NodeHandle nh;
    points_pub_ = nh.advertise<sensor_msgs::PointCloud2>("map_points", 1, true);
    grid_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
    subs_.push_back(nh.subscribe<sensor_msgs::PointCloud2>(
        "map_points", 1, [=](const sensor_msgs::PointCloud2::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          if (!slam_points_) slam_points_ = m;  // the Slam's (latched, before ours)
        }));
    subs_.push_back(nh.subscribe<nav_msgs::OccupancyGrid>(
        "map", 1, [=](const nav_msgs::OccupancyGrid::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          if (!slam_grid_) slam_grid_ = m;
        }));
    subs_.push_back(nh.subscribe<rosgraph_msgs::Log>("/rosout", 1000,
                                                     [=](const rosgraph_msgs::Log::ConstPtr& m) {
                                                       std::lock_guard<std::mutex> lock(mutex_);
                                                       logs_.push_back(m->msg);
                                                     }));
    exception_watch_.watch(nh, {std::begin(kNodes), std::end(kNodes)});
    ASSERT_TRUE(ros::service::waitForService("slam/save_map", ros::Duration(60.0)));
    ASSERT_TRUE(ros::service::waitForService("make_plan", ros::Duration(60.0)));
    ASSERT_TRUE(waitFor(
        [] {
          std::lock_guard<std::mutex> lock(mutex_);
          return slam_points_ && slam_grid_;
        },
        30.0))
        << "no map_points / map from the Slam";
    char dir[] = "/tmp/sparse_nav_fault_io_XXXXXX";
    ASSERT_NE(::mkdtemp(dir), nullptr);
    dir_ = dir;
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
    // The static ROS handles go while roscpp is alive (destroyed at exit they would unsubscribe
    // from a freed TopicManager: see fault_injection_test).
    exception_watch_.shutdown();
    subs_.clear();
    points_pub_ = ros::Publisher();
    grid_pub_ = ros::Publisher();
    spinner_->stop();
    delete spinner_;
  }

  static SaveMap::Response save(const std::string& path) {
    SaveMap srv;
    srv.request.path = path;
    EXPECT_TRUE(ros::service::call("slam/save_map", srv)) << "~save_map did not answer";
    return srv.response;
  }
  /// The manager and both nodes' services still answer.
  static void expectAlive(const std::string& after) {
    for (const char* service :
         {"/sparse_nav_manager/list", "/slam/save_map", "/make_plan", "/planner/go_to_place"})
      EXPECT_TRUE(ros::service::exists(service, false)) << service << " gone after " << after;
  }
  /// make_plan FrontDoor -> Hallway (config/places.yaml) in the map frame (no tf needed): the
  /// path's poses (empty: no plan) and how long the call took (wall s).
  static std::vector<geometry_msgs::PoseStamped> planFrontDoorToHallway(double* seconds = nullptr) {
    nav_msgs::GetPlan srv;
    srv.request.start.header.frame_id = "map";
    srv.request.start.pose = conv::toPoseMsg(core::Pose2(0.7, 0.8, 0.0));
    srv.request.goal.header.frame_id = "map";
    srv.request.goal.pose = conv::toPoseMsg(core::Pose2(5.0, 0.8, 0.0));
    const auto start = std::chrono::steady_clock::now();
    EXPECT_TRUE(ros::service::call("make_plan", srv)) << "make_plan did not answer";
    if (seconds)
      *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return srv.response.plan.poses;
  }
  static bool logged(const std::string& text) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const std::string& m : logs_)
      if (m.find(text) != std::string::npos) return true;
    return false;
  }
  static std::vector<std::string> entries(const std::string& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename());
    return names;
  }
  static std::string bytesOf(const std::string& path) { return io::readFileBytes(path); }
  /// Checks the full-disk behaviour in `dir`, which holds the old map at `dir`/map.snavmap:
  /// the save fails with ENOSPC, the old file stays, no temporary is left.
  static void expectFullDiskRefused(const std::string& dir, const std::string& what) {
    const std::string path = dir + "/map.snavmap";
    const std::string old = bytesOf(path);
    const SaveMap::Response r = save(path);
    EXPECT_FALSE(r.success) << what << ": saved on a full disk: " << r.message;
    EXPECT_NE(r.message.find("No space left on device"), std::string::npos) << what << r.message;
    EXPECT_NE(r.message.find(path), std::string::npos) << what << ": " << r.message;
    EXPECT_EQ(bytesOf(path), old) << what << ": the old file changed";
    for (const std::string& name : entries(dir))
      EXPECT_EQ(name.find(".tmp."), std::string::npos) << what << ": left " << name;
    expectAlive(what);
  }

  static ros::AsyncSpinner* spinner_;
  static ros::Publisher points_pub_, grid_pub_;
  static std::vector<ros::Subscriber> subs_;
  static std::mutex mutex_;
  static sensor_msgs::PointCloud2::ConstPtr slam_points_;
  static nav_msgs::OccupancyGrid::ConstPtr slam_grid_;
  static std::vector<std::string> logs_;
  static test::CallbackExceptionWatch exception_watch_;
  static std::string dir_;
};

ros::AsyncSpinner* FaultInjectionIo::spinner_ = nullptr;
ros::Publisher FaultInjectionIo::points_pub_, FaultInjectionIo::grid_pub_;
std::vector<ros::Subscriber> FaultInjectionIo::subs_;
std::mutex FaultInjectionIo::mutex_;
sensor_msgs::PointCloud2::ConstPtr FaultInjectionIo::slam_points_;
nav_msgs::OccupancyGrid::ConstPtr FaultInjectionIo::slam_grid_;
std::vector<std::string> FaultInjectionIo::logs_;
test::CallbackExceptionWatch FaultInjectionIo::exception_watch_;
std::string FaultInjectionIo::dir_;

TEST_F(FaultInjectionIo, SaveMapToAVanishingDirectory) {
  const std::string dir = dir_ + "/vanishing";
  ASSERT_TRUE(fs::create_directory(dir));
  const std::string path = dir + "/map.snavmap";
  SaveMap::Response r = save(path);
  ASSERT_TRUE(r.success) << r.message;
  fs::remove_all(dir);
  r = save(path);
  EXPECT_FALSE(r.success) << "saved into a removed directory: " << r.message;
  EXPECT_NE(r.message.find(path), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("No such file or directory"), std::string::npos) << r.message;
  EXPECT_FALSE(fs::exists(dir)) << "the save re-created the directory";
  expectAlive("~save_map into a removed directory");
  ASSERT_TRUE(fs::create_directory(dir));  // the directory is back: saving works again
  r = save(path);
  EXPECT_TRUE(r.success) << r.message;
  EXPECT_GT(fs::file_size(path), 1000u);
}

// A real full disk: a 256 KiB tmpfs (the flat's map is ~60 KB), filled up. Needs the right to
// mount (root); without it the case is skipped and the seam below still runs.
TEST_F(FaultInjectionIo, SaveMapToAFullTmpfs) {
  const std::string dir = dir_ + "/tmpfs";
  ASSERT_TRUE(fs::create_directory(dir));
  if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=256k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno)
                 << "): only the I/O seam's full disk is tested";
  const std::string path = dir + "/map.snavmap";
  SaveMap::Response r = save(path);
  ASSERT_TRUE(r.success) << r.message;
  {
    // Fill the disk: write until ENOSPC.
    std::ofstream filler(dir + "/filler", std::ios::binary);
    const std::string block(4096, 'f');
    while (filler.write(block.data(), block.size())) {
    }
  }
  expectFullDiskRefused(dir, "a full tmpfs");
  fs::remove(dir + "/filler");
  r = save(path);
  EXPECT_TRUE(r.success) << "no save once there was room again: " << r.message;
  EXPECT_EQ(::umount(dir.c_str()), 0) << std::strerror(errno);
}

// The full-disk seam of the I/O layer (io::setFullDiskForTesting), set for the manager by
// fault_injection_io.test through SPARSE_NAV_TEST_FULL_DISK=DIR:0: every write into DIR fails
// with ENOSPC, on any machine.
TEST_F(FaultInjectionIo, SaveMapToAFullDiskThroughTheIoSeam) {
  std::string dir;
  ASSERT_TRUE(ros::param::get("~full_dir", dir) && !dir.empty());
  fs::create_directories(dir);
  // The old file, written by this process (no seam here): a copy of the demo map.
  std::string demo_map;
  ASSERT_TRUE(ros::param::get("~demo_map", demo_map));
  fs::copy_file(demo_map, dir + "/map.snavmap", fs::copy_options::overwrite_existing);
  expectFullDiskRefused(dir, "the I/O seam's full disk");
  // Elsewhere the Slam saves as before (the seam is limited to its directory).
  const SaveMap::Response r = save(dir_ + "/elsewhere.snavmap");
  EXPECT_TRUE(r.success) << r.message;
  fs::remove_all(dir);
}

TEST_F(FaultInjectionIo, PlannerEmptyMap) {
  std::vector<geometry_msgs::PoseStamped> before;
  ASSERT_TRUE(waitFor(
      [&] {
        before = planFrontDoorToHallway();
        return !before.empty();
      },
      30.0))
      << "no plan on the Slam's map";
  sensor_msgs::PointCloud2 empty;
  conv::toPointCloud2({}, empty);
  empty.header.frame_id = "map";
  empty.header.stamp = ros::Time::now();
  points_pub_.publish(empty);
  nav_msgs::OccupancyGrid empty_grid;
  empty_grid.header = empty.header;
  empty_grid.info.resolution = 0.05;
  empty_grid.info.origin.orientation.w = 1.0;
  grid_pub_.publish(empty_grid);
  EXPECT_TRUE(waitFor([] { return logged("graph not built") || logged("ignoring map"); }, 10.0))
      << "no warning about the empty map";
  ros::WallDuration(1.5).sleep();  // a rebuild period or three
  EXPECT_FALSE(planFrontDoorToHallway().empty()) << "the last good graph was not kept";
  expectAlive("an empty map");
  // The real map back.
  points_pub_.publish(slam_points_);
  grid_pub_.publish(slam_grid_);
  ros::WallDuration(1.5).sleep();
  EXPECT_EQ(planFrontDoorToHallway().size(), before.size());
}

// 1 M points: the flat's map points, each with ~N - 1 copies within 1 cm (a map far denser than
// the Mapper makes, with the same walls).
TEST_F(FaultInjectionIo, PlannerMillionPointMap) {
  const std::vector<geometry_msgs::PoseStamped> before = planFrontDoorToHallway();
  ASSERT_FALSE(before.empty());
  std::vector<Eigen::Vector2d> slam;
  ASSERT_TRUE(conv::fromPointCloud2(*slam_points_, slam, nullptr));
  ASSERT_FALSE(slam.empty());
  std::vector<Eigen::Vector2d> big;
  big.reserve(1000000);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.01, 0.01);
  for (std::size_t i = 0; big.size() < 1000000; ++i) {
    const Eigen::Vector2d& p = slam[i % slam.size()];
    big.emplace_back(p.x() + jitter(rng), p.y() + jitter(rng));
  }
  sensor_msgs::PointCloud2 cloud;
  conv::toPointCloud2(big, cloud);
  cloud.header.frame_id = "map";
  cloud.header.stamp = ros::Time::now();
  const std::size_t logs_before = [] {
    std::lock_guard<std::mutex> lock(mutex_);
    return logs_.size();
  }();
  points_pub_.publish(cloud);
  // While the graph is built, make_plan answers (the previous graph), each within 2 s.
  double worst = 0.0;
  int calls = 0;
  const auto start = std::chrono::steady_clock::now();
  for (; std::chrono::steady_clock::now() - start < std::chrono::seconds(10); ++calls) {
    double seconds = 0.0;
    planFrontDoorToHallway(&seconds);
    worst = std::max(worst, seconds);
    ros::WallDuration(0.1).sleep();
  }
  std::cout << "1 M point map: " << calls << " make_plan calls, slowest " << worst << " s\n";
  EXPECT_LT(worst, 2.0) << "make_plan blocked while the 1 M point graph was built";
  // The build is announced with the map's size and ends (built or refused), both logged.
  const auto since = [&](const std::string& text) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t i = logs_before; i < logs_.size(); ++i)
      if (logs_[i].find(text) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(waitFor([&] { return since("a map of 1000000 sites"); }, 10.0))
      << "no warning naming the large map";
  EXPECT_TRUE(waitFor([&] { return since("graph rebuilt") || since("graph not built"); }, 120.0))
      << "the 1 M point graph build never ended";
  expectAlive("a map of 1 M points");
  // The real map back: the same plan as before.
  points_pub_.publish(slam_points_);
  EXPECT_TRUE(waitFor([&] { return planFrontDoorToHallway().size() == before.size(); }, 60.0))
      << "plans did not come back to the real map's";
}

TEST_F(FaultInjectionIo, NoCallbackThrew) { EXPECT_EQ(exception_watch_.problems(), ""); }

}  // namespace
}  // namespace sparse_nav

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "fault_injection_io_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
