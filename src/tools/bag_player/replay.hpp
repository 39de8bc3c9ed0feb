#pragma once
// bag_player's pieces (main.cpp drives the replay): its parameters, the bag's items, the
// results the consumers send back (results.hpp), replay.json and the ~optimize call.

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/LaserScan.h>
#include <sparse_nav/SaveMap.h>
#include <std_srvs/Trigger.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "sparse_nav/core/slam/occupancy_render.hpp"
#include "sparse_nav/io/json_writer.hpp"
#include "sparse_nav/io/map_server_map.hpp"
#include "sparse_nav/io/tum.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/params.hpp"
#include "sparse_nav/ros/time_math.hpp"

namespace sparse_nav::bag_player {

namespace conv = ros_conversions;
using WallClock = std::chrono::steady_clock;

inline std::string withoutSlash(const std::string& name) {
  return !name.empty() && name[0] == '/' ? name.substr(1) : name;
}
inline bool sameTopic(const std::string& a, const std::string& b) {
  return withoutSlash(a) == withoutSlash(b);
}
inline double secondsSince(WallClock::time_point t) {
  return std::chrono::duration<double>(WallClock::now() - t).count();
}

/// The shortest decimal that is `f` as a float32, as a double: the grid's float32 resolution
/// 0.05f is written as 0.05 (what map_saver writes), not 0.05000000074505806.
double shortestDecimal(float f);

struct Params {
  std::string bag, out;
  std::string scan_topic = "scan", odom_topic = "odom";
  std::string base_frame = "base_link", odom_frame = "odom";
  bool use_odometry = true;  ///< the Slam's: only to warn about a bag without odometry
  std::string save_map_service = "slam/save_map";
  /// trajectory.tum: every pose of the final trajectory (path order), not only this bag's scans
  /// (a Slam that continued a saved map has the earlier sessions' scans in it too).
  bool whole_trajectory = false;
  /// Replay only the scans [first_scan, first_scan + scan_count) of the bag (scan_count < 0: to
  /// the end), with the tf and odometry recorded since the scan before and every static
  /// transform: one bag as two mapping sessions (bench/continue_mapping.sh).
  int first_scan = 0, scan_count = -1;
  std::string optimize_service;  ///< "" = the front end's result is the final one
  double result_timeout = 10.0;  ///< wall s per scan
  double start_timeout = 60.0;   ///< wall s for the consumers to connect
  double map_settle = 2.5;       ///< wall s to wait for a last map after the final trajectory
  int give_up_after = 5;         ///< consecutive scans without a result before giving up
  /// > 0: no faster than this many times real time (a robot's pace, for what the Slam's
  /// worker threads can do meanwhile); 0: as fast as the Slam answers.
  double max_rate = 0.0;
};

bool loadParams(const ros::NodeHandle& pnh, Params& p);

enum class Kind { kStatic, kTf, kOdom, kScan };

struct Item {
  std::shared_ptr<const rosbag::MessageInstance> message;  // not assignable: held by pointer
  Kind kind;
  ros::Time time;  ///< record time
};

/// The bag's messages we replay, by record time; at equal times the scan comes last, so that
/// the tf and odometry recorded with it are out before it.
std::vector<Item> readItems(rosbag::View& view, const Params& p);

/// The items of ~first_scan / ~scan_count (Params): those scans, the tf and odometry recorded
/// after the scan before the first one (up to the last one), and every static transform before
/// the last one.
std::vector<Item> scanRange(const std::vector<Item>& items, const Params& p);

/// What replay.json reports; written on success and on every failure after ~out exists.
struct Report {
  std::size_t scans_in_bag = 0, sent = 0, results = 0, dropped = 0;
  double bag_s = 0.0, replay_s = 0.0, wall_s = 0.0;
  std::vector<double> wait_ms;
  bool ok = false;
  std::string reason;            ///< "" when ok
  std::string optimize;          ///< the ~optimize answer ("" when not called)
  std::string optimize_problem;  ///< why ~optimize gave no result ("" when it did)
  double optimize_s = 0.0;
};

void writeReport(const std::string& out, const Params& p, const Report& r);

class Results;

/// Calls the Slam's ~optimize once every scan is in its trajectory (the batch pass then sees
/// the whole run); on success `path` becomes the corrected trajectory it publishes (nullptr when
/// none came). False when the call failed (report.optimize_problem says why; `path` is kept).
bool optimizeRun(ros::NodeHandle& nh, const Params& p, Results& results, Report& report,
                 nav_msgs::Path::ConstPtr& path);

}  // namespace sparse_nav::bag_player
