// bag_player: replays a rosbag into the SLAM nodelets with flow control, then collects the
// results. `rosbag play` cannot wait for a consumer, so on a loaded machine it either drops
// scans (queues overflow) or must play slowly; this node publishes one scan, waits for the Slam
// nodelet's `pose` with that scan's stamp, and only then goes on, so it runs as fast as the
// pipeline keeps up and drops nothing. A scan without a result within ~result_timeout (wall
// seconds) is counted as dropped and reported. The replay gives up, writes ~out/replay.json
// with "ok": false and the "reason", and exits 1 when
//   - the Slam is gone: its ~save_map_service no longer answers (probed every 0.5 s while a
//     scan waits; a crashed manager is seen within a second), or
//   - ~give_up_after consecutive scans got no result (default 5; the Slam is up but answers
//     nothing, e.g. it waits for odometry the bag does not have).
//
//   reads       ~bag with the rosbag_storage API: /tf, /tf_static (tf2_msgs/TFMessage),
//               ~scan_topic (sensor_msgs/LaserScan), ~odom_topic (nav_msgs/Odometry)
//   publishes   /clock (rosgraph_msgs/Clock: the bag's record times, never backwards), /tf,
//               /tf_static (latched, every static transform so far), scan, odom
//   subscribes  pose (Slam's per-scan result), trajectory (nav_msgs/Path), map (latched grid)
//   calls       ~optimize_service (std_srvs/Trigger, "" = none) after the last scan's result:
//               the Slam's batch loop closure of the whole run, whose corrected trajectory and
//               map are the ones written; then ~save_map_service (sparse_nav/SaveMap)
//   writes      ~out/map (the Slam's map file, via ~save_map_service), ~out/map.pgm +
//               ~out/map.yaml (the last `map` grid, io/map_server_map.hpp), ~out/trajectory.tum
//               (one line per scan, bag order, from the final `trajectory`; with
//               ~whole_trajectory true every pose of it, e.g. a continued map's earlier
//               sessions too), ~out/published.tum (each scan's `pose` as the Slam
//               published it when the scan came), ~out/online.tum (the trajectory
//               before ~optimize, if called), ~out/replay.json
//               (scans, results, dropped, wall time, bag duration, real-time factor, "ok",
//               "reason": "" when ok, else why not); an old replay.json is removed at start, so
//               a script never reads a stale one
//   exit code   0: every scan got its result and every file was written; 1 otherwise (then
//               replay.json says why, whenever ~out could be created).
//
// Order: everything recorded up to a scan's record time (tf, odom) is published before the
// scan, so the scan's odometry is in the tf buffer when its cloud reaches the Slam's tf filter.
// While waiting, the clock creeps forward (1 ms per 10 ms wall, never past the next message's
// record time) so that a tf wait in a consumer, which sleeps in sim time, cannot stall forever.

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
namespace {

namespace conv = ros_conversions;
using WallClock = std::chrono::steady_clock;

std::string withoutSlash(const std::string& name) {
  return !name.empty() && name[0] == '/' ? name.substr(1) : name;
}
bool sameTopic(const std::string& a, const std::string& b) {
  return withoutSlash(a) == withoutSlash(b);
}
double secondsSince(WallClock::time_point t) {
  return std::chrono::duration<double>(WallClock::now() - t).count();
}

/// The shortest decimal that is `f` as a float32, as a double: the grid's float32 resolution
/// 0.05f is written as 0.05 (what map_saver writes), not 0.05000000074505806.
double shortestDecimal(float f) {
  char text[32];
  for (int digits = 1; digits <= 9; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, static_cast<double>(f));
    if (std::strtof(text, nullptr) == f) return std::strtod(text, nullptr);
  }
  return f;
}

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

/// What the consumers send back; filled on the spinner thread, read by the main thread.
class Results {
 public:
  void onPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    poses_.insert(msg->header.stamp);
    published_.emplace(msg->header.stamp, conv::fromPoseMsg(msg->pose.pose));
    changed_.notify_all();
  }
  void onTrajectory(const nav_msgs::Path::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    trajectory_ = msg;
    ++trajectories_;
    map_after_trajectory_ = false;
    changed_.notify_all();
  }
  void onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    map_ = msg;
    map_after_trajectory_ = true;
    changed_.notify_all();
  }
  /// Waits up to `seconds` (wall) for a pose stamped `stamp`, calling `idle` every 10 ms;
  /// false on timeout, shutdown, or when `idle` returns false (stop waiting).
  template <typename Idle>
  bool waitForPose(const ros::Time& stamp, double seconds, Idle idle) {
    const auto deadline = WallClock::now() + std::chrono::duration<double>(seconds);
    std::unique_lock<std::mutex> lock(mutex_);
    while (!poses_.count(stamp)) {
      if (WallClock::now() >= deadline || !ros::ok()) return false;
      changed_.wait_for(lock, std::chrono::milliseconds(10));
      if (!poses_.count(stamp)) {
        lock.unlock();
        const bool go_on = idle();
        lock.lock();
        if (!go_on) return poses_.count(stamp) > 0;
      }
    }
    return true;
  }
  /// Waits for a trajectory holding every stamp of `stamps` (exactly those when `exact`; a
  /// scan given up on may still have been mapped late) and returns it.
  nav_msgs::Path::ConstPtr waitForTrajectory(const std::multiset<ros::Time>& stamps, bool exact,
                                             double seconds) {
    const auto deadline = WallClock::now() + std::chrono::duration<double>(seconds);
    std::unique_lock<std::mutex> lock(mutex_);
    while (ros::ok()) {
      if (trajectory_ && trajectory_->poses.size() >= stamps.size()) {
        std::multiset<ros::Time> got;
        for (const auto& p : trajectory_->poses) got.insert(p.header.stamp);
        if (exact ? got == stamps
                  : std::includes(got.begin(), got.end(), stamps.begin(), stamps.end()))
          return trajectory_;
      }
      if (changed_.wait_until(lock, deadline) == std::cv_status::timeout) break;
    }
    return nullptr;
  }
  /// Trajectories received so far.
  std::size_t trajectoryCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return trajectories_;
  }
  /// After a call that published a new trajectory before it answered (the Slam's ~optimize):
  /// waits for a trajectory beyond the first `count` (at most `seconds`), then `settle` s more
  /// (one published before the call may still have been on its way; a publisher's messages
  /// arrive in order, so the latest after that is the call's), and returns the latest.
  nav_msgs::Path::ConstPtr trajectoryAfter(std::size_t count, double seconds, double settle) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!changed_.wait_until(lock, WallClock::now() + std::chrono::duration<double>(seconds),
                             [&] { return trajectories_ > count || !ros::ok(); }) ||
        !ros::ok())
      return nullptr;
    lock.unlock();
    std::this_thread::sleep_for(std::chrono::duration<double>(settle));
    lock.lock();
    return trajectory_;
  }
  /// The latest map: one published after the final trajectory if it comes within `seconds`
  /// (the Slam timer publishes the map right after the trajectory when it changed), else the
  /// latched one (the map did not change since it).
  nav_msgs::OccupancyGrid::ConstPtr finalMap(double seconds) {
    const auto deadline = WallClock::now() + std::chrono::duration<double>(seconds);
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_until(lock, deadline, [&] { return map_after_trajectory_ || !ros::ok(); });
    return map_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::set<ros::Time> poses_;
  std::multimap<ros::Time, core::Pose2> published_;  ///< each pose message, as it came

 public:
  /// Each scan's pose as published (the first one per stamp), in `stamps` order.
  std::vector<io::StampedPose> published(const std::vector<ros::Time>& stamps) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<io::StampedPose> out;
    for (const ros::Time& t : stamps)
      if (const auto it = published_.find(t); it != published_.end())
        out.push_back({conv::toSeconds(t), it->second});
    return out;
  }

 private:
  nav_msgs::Path::ConstPtr trajectory_;
  std::size_t trajectories_ = 0;
  nav_msgs::OccupancyGrid::ConstPtr map_;
  bool map_after_trajectory_ = false;
};

bool loadParams(const ros::NodeHandle& pnh, Params& p) {
  for (const std::string& error : {
           ros_params::get(pnh, "bag", p.bag),
           ros_params::get(pnh, "out", p.out),
           ros_params::get(pnh, "scan_topic", p.scan_topic),
           ros_params::get(pnh, "odom_topic", p.odom_topic),
           ros_params::get(pnh, "base_frame", p.base_frame),
           ros_params::get(pnh, "odom_frame", p.odom_frame),
           ros_params::get(pnh, "use_odometry", p.use_odometry),
           ros_params::get(pnh, "save_map_service", p.save_map_service),
           ros_params::get(pnh, "optimize_service", p.optimize_service),
           ros_params::get(pnh, "result_timeout", p.result_timeout),
           ros_params::get(pnh, "start_timeout", p.start_timeout),
           ros_params::get(pnh, "map_settle", p.map_settle),
           ros_params::get(pnh, "give_up_after", p.give_up_after),
           ros_params::get(pnh, "whole_trajectory", p.whole_trajectory),
           ros_params::get(pnh, "first_scan", p.first_scan),
           ros_params::get(pnh, "scan_count", p.scan_count),
           ros_params::get(pnh, "max_rate", p.max_rate),
       }) {
    if (!error.empty()) {  // a wrong type: an error, not silently the default
      ROS_ERROR("bag_player: %s", error.c_str());
      return false;
    }
  }
  if (p.first_scan < 0) {
    ROS_ERROR("bag_player: ~first_scan must be >= 0");
    return false;
  }
  if (p.bag.empty()) {
    ROS_ERROR("bag_player: parameter ~bag (the bag file) is required");
    return false;
  }
  if (p.out.empty()) {
    ROS_ERROR("bag_player: parameter ~out (the output directory) is required");
    return false;
  }
  if (!(p.result_timeout > 0.0) || !(p.start_timeout > 0.0) || !(p.map_settle >= 0.0)) {
    ROS_ERROR("bag_player: ~result_timeout and ~start_timeout must be > 0, ~map_settle >= 0");
    return false;
  }
  if (!(p.max_rate >= 0.0)) {
    ROS_ERROR("bag_player: ~max_rate must be >= 0 (0: as fast as the Slam answers)");
    return false;
  }
  if (p.give_up_after < 1) {
    ROS_ERROR("bag_player: ~give_up_after must be >= 1 (consecutive scans without a result)");
    return false;
  }
  return true;
}

enum class Kind { kStatic, kTf, kOdom, kScan };

struct Item {
  std::shared_ptr<const rosbag::MessageInstance> message;  // not assignable: held by pointer
  Kind kind;
  ros::Time time;  ///< record time
};

/// The bag's messages we replay, by record time; at equal times the scan comes last, so that
/// the tf and odometry recorded with it are out before it.
std::vector<Item> readItems(rosbag::View& view, const Params& p) {
  std::vector<Item> items;
  for (const rosbag::MessageInstance& m : view) {
    const std::string& topic = m.getTopic();
    std::optional<Kind> kind;
    if (sameTopic(topic, "tf_static"))
      kind = Kind::kStatic;
    else if (sameTopic(topic, "tf"))
      kind = Kind::kTf;
    else if (sameTopic(topic, p.odom_topic) && m.getDataType() == "nav_msgs/Odometry")
      kind = Kind::kOdom;
    else if (sameTopic(topic, p.scan_topic) && m.getDataType() == "sensor_msgs/LaserScan")
      kind = Kind::kScan;
    if (kind)
      items.push_back({std::make_shared<const rosbag::MessageInstance>(m), *kind, m.getTime()});
  }
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    if (a.time != b.time) return a.time < b.time;
    return (a.kind == Kind::kScan) < (b.kind == Kind::kScan);
  });
  return items;
}

/// The items of ~first_scan / ~scan_count (Params): those scans, the tf and odometry recorded
/// after the scan before the first one (up to the last one), and every static transform before
/// the last one.
std::vector<Item> scanRange(const std::vector<Item>& items, const Params& p) {
  const auto first = static_cast<std::size_t>(p.first_scan);
  std::vector<std::size_t> scan_at;  // item index of each scan
  for (std::size_t i = 0; i < items.size(); ++i)
    if (items[i].kind == Kind::kScan) scan_at.push_back(i);
  if (first >= scan_at.size()) return {};
  const std::size_t last =
      p.scan_count < 0 ? scan_at.size() - 1
                       : std::min(scan_at.size() - 1,
                                  first + static_cast<std::size_t>(std::max(p.scan_count, 1)) - 1);
  const std::size_t begin = first == 0 ? 0 : scan_at[first - 1] + 1;
  std::vector<Item> out;
  for (std::size_t i = 0; i <= scan_at[last]; ++i)
    if (items[i].kind == Kind::kStatic || i >= begin) out.push_back(items[i]);
  return out;
}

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

void writeReport(const std::string& out, const Params& p, const Report& r) {
  std::vector<double> sorted = r.wait_ms;
  std::sort(sorted.begin(), sorted.end());
  auto quantile = [&](double q) {
    return sorted.empty() ? 0.0 : sorted[static_cast<std::size_t>(q * (sorted.size() - 1))];
  };
  io::Json j = io::Json::object();
  j["bag"] = p.bag;
  j["scans"] = r.scans_in_bag;
  j["scans_sent"] = r.sent;
  j["results"] = r.results;
  j["dropped"] = r.dropped;
  j["bag_duration_s"] = r.bag_s;
  j["replay_wall_s"] = r.replay_s;
  j["wall_s"] = r.wall_s;
  j["real_time_factor"] = r.replay_s > 0.0 ? r.bag_s / r.replay_s : 0.0;
  j["result_wait_ms"]["median"] = quantile(0.5);
  j["result_wait_ms"]["p99"] = quantile(0.99);
  j["result_wait_ms"]["max"] = sorted.empty() ? 0.0 : sorted.back();
  if (!p.optimize_service.empty()) {
    j["optimize"]["message"] = r.optimize;
    j["optimize"]["wall_s"] = r.optimize_s;
  }
  j["ok"] = r.ok;
  j["reason"] = r.reason;
  io::writeJson(out + "/replay.json", j);
}

/// Calls the Slam's ~optimize once every scan is in its trajectory (the batch pass then sees
/// the whole run); on success `path` becomes the corrected trajectory it publishes (nullptr when
/// none came). False when the call failed (report.optimize_problem says why; `path` is kept).
bool optimizeRun(ros::NodeHandle& nh, const Params& p, Results& results, Report& report,
                 nav_msgs::Path::ConstPtr& path) {
  const std::size_t before = results.trajectoryCount();
  const auto start = WallClock::now();
  std_srvs::Trigger optimize;
  ros::ServiceClient client = nh.serviceClient<std_srvs::Trigger>(p.optimize_service);
  if (!client.waitForExistence(ros::Duration(5.0)) || !client.call(optimize)) {
    report.optimize_problem = p.optimize_service + " did not answer";
  } else if (!optimize.response.success) {
    report.optimize_problem = p.optimize_service + " failed: " + optimize.response.message;
  } else {
    ROS_INFO("bag_player: %s: %s", p.optimize_service.c_str(), optimize.response.message.c_str());
    path = results.trajectoryAfter(before, p.result_timeout + 5.0, 0.3);
  }
  if (!report.optimize_problem.empty())
    ROS_ERROR("bag_player: %s", report.optimize_problem.c_str());
  report.optimize = optimize.response.message;
  report.optimize_s = std::chrono::duration<double>(WallClock::now() - start).count();
  return report.optimize_problem.empty();
}

int run() {
  ros::NodeHandle nh, pnh("~");
  Params p;
  if (!loadParams(pnh, p)) return 1;

  // The output directory first, so that every later failure is in replay.json; an old
  // replay.json goes now, so that a script never reads the previous run's.
  std::error_code ec;
  std::filesystem::create_directories(p.out, ec);
  if (!std::filesystem::is_directory(p.out, ec)) {
    ROS_ERROR("bag_player: cannot create output directory %s", p.out.c_str());
    return 1;
  }
  const std::string out = std::filesystem::absolute(p.out).string();
  std::filesystem::remove(out + "/replay.json", ec);
  Report report;
  const auto started = WallClock::now();
  auto fail = [&](const std::string& reason) {
    ROS_ERROR("bag_player: giving up: %s", reason.c_str());
    report.ok = false;
    report.reason = reason;
    report.wall_s = secondsSince(started);
    try {
      writeReport(out, p, report);
    } catch (const std::exception& e) {
      ROS_ERROR("bag_player: replay.json not written: %s", e.what());
    }
    std::printf(
        "bag_player: FAILED: %s (%zu scans, %zu sent, %zu results, %zu dropped; see "
        "%s/replay.json)\n",
        reason.c_str(), report.scans_in_bag, report.sent, report.results, report.dropped,
        out.c_str());
    std::fflush(stdout);
    return 1;
  };

  rosbag::Bag bag;
  std::vector<Item> items;
  std::unique_ptr<rosbag::View> view;
  try {
    bag.open(p.bag, rosbag::bagmode::Read);
    view = std::make_unique<rosbag::View>(bag);
    items = readItems(*view, p);
  } catch (const rosbag::BagException& e) {
    return fail(p.bag + ": not a readable rosbag: " + e.what());
  }
  if (p.first_scan > 0 || p.scan_count >= 0) items = scanRange(items, p);
  const std::size_t scans_in_bag = static_cast<std::size_t>(std::count_if(
      items.begin(), items.end(), [](const Item& i) { return i.kind == Kind::kScan; }));
  report.scans_in_bag = scans_in_bag;
  if (scans_in_bag == 0)
    return fail(p.bag + " has no sensor_msgs/LaserScan on '" + p.scan_topic + "'");
  report.bag_s = ros_time::secondsBetween(items.front().time, items.back().time);

  // What the bag's tf holds: a bag without any tf for its laser frame (the scan_tools demo bags)
  // gets an identity base_frame -> laser, as sparse_nav_offline map assumes for such bags; a
  // leading '/' on the scan's frame is dropped (tf2 rejects it), as the offline tool does.
  std::set<std::string> tf_children;
  bool odometry_edge = false;
  std::string laser_frame;
  for (const Item& item : items) {
    if (item.kind == Kind::kScan && laser_frame.empty()) {
      if (const auto scan = item.message->instantiate<sensor_msgs::LaserScan>())
        laser_frame = withoutSlash(scan->header.frame_id);
    }
    if (item.kind != Kind::kTf && item.kind != Kind::kStatic) continue;
    if (const auto msg = item.message->instantiate<tf2_msgs::TFMessage>())
      for (const auto& t : msg->transforms) {
        tf_children.insert(withoutSlash(t.child_frame_id));
        odometry_edge |= withoutSlash(t.header.frame_id) == p.odom_frame &&
                         withoutSlash(t.child_frame_id) == p.base_frame;
      }
  }
  std::optional<geometry_msgs::TransformStamped> assumed_mounting;
  if (!laser_frame.empty() && laser_frame != p.base_frame && !tf_children.count(laser_frame)) {
    ROS_WARN(
        "bag_player: the bag has no tf for the laser frame '%s': publishing an identity %s -> "
        "%s (the laser at the base origin), as sparse_nav_offline map assumes",
        laser_frame.c_str(), p.base_frame.c_str(), laser_frame.c_str());
    geometry_msgs::TransformStamped t;
    t.header.stamp = items.front().time;
    t.header.frame_id = p.base_frame;
    t.child_frame_id = laser_frame;
    t.transform.rotation.w = 1.0;
    assumed_mounting = t;
  }
  if (p.use_odometry && !odometry_edge)
    ROS_WARN(
        "bag_player: the bag has no tf %s -> %s: with use_odometry true the Slam waits for "
        "odometry and every scan will be dropped; for a bag without odometry pass "
        "use_odometry:=false",
        p.odom_frame.c_str(), p.base_frame.c_str());

  ros::Publisher clock_pub = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  ros::Publisher tf_pub = nh.advertise<tf2_msgs::TFMessage>("/tf", 1000);
  ros::Publisher static_pub = nh.advertise<tf2_msgs::TFMessage>("/tf_static", 10, true);
  ros::Publisher scan_pub = nh.advertise<sensor_msgs::LaserScan>("scan", 100);
  ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>("odom", 1000);
  Results results;
  ros::Subscriber pose_sub = nh.subscribe("pose", 100, &Results::onPose, &results);
  ros::Subscriber trajectory_sub = nh.subscribe("trajectory", 2, &Results::onTrajectory, &results);
  ros::Subscriber map_sub = nh.subscribe("map", 2, &Results::onMap, &results);
  ros::AsyncSpinner spinner(1);
  spinner.start();

  // The clock never publishes 0 ("no clock yet" to roscpp) and never goes backwards (tf
  // listeners clear their buffer on a jump back).
  ros::Time clock = std::max(items.front().time, ros::Time(0, 1));
  auto publishClock = [&](const ros::Time& t) {
    if (t > clock) clock = t;
    rosgraph_msgs::Clock msg;
    msg.clock = clock;
    clock_pub.publish(msg);
  };

  // Wait for the pipeline: a scan subscriber (LaserBridge), tf and clock subscribers, a pose
  // publisher (Slam) and the save service.
  const auto start_wait = WallClock::now();
  while (ros::ok() && (scan_pub.getNumSubscribers() == 0 || tf_pub.getNumSubscribers() == 0 ||
                       clock_pub.getNumSubscribers() == 0 || pose_sub.getNumPublishers() == 0 ||
                       !ros::service::exists(p.save_map_service, false))) {
    if (secondsSince(start_wait) > p.start_timeout) {
      char text[400];
      std::snprintf(text, sizeof text,
                    "the pipeline did not come up within %.0f s (subscribers: scan %u, /tf %u, "
                    "/clock %u; pose publishers %u; service %s %s)",
                    p.start_timeout, scan_pub.getNumSubscribers(), tf_pub.getNumSubscribers(),
                    clock_pub.getNumSubscribers(), pose_sub.getNumPublishers(),
                    p.save_map_service.c_str(),
                    ros::service::exists(p.save_map_service, false) ? "up" : "missing");
      return fail(text);
    }
    publishClock(clock);
    ros::WallDuration(0.05).sleep();
  }
  if (!ros::ok()) return fail("shut down before the replay started");
  ROS_INFO("bag_player: %s: %zu scans, pipeline up after %.1f s; replaying", p.bag.c_str(),
           scans_in_bag, secondsSince(start_wait));

  const auto replay_start = WallClock::now();
  std::map<std::string, geometry_msgs::TransformStamped> statics;
  if (assumed_mounting) {
    statics[assumed_mounting->child_frame_id] = *assumed_mounting;
    tf2_msgs::TFMessage all;
    all.transforms.push_back(*assumed_mounting);
    static_pub.publish(all);
  }
  std::vector<ros::Time> scan_stamps;  // bag order
  std::vector<bool> got_result;
  std::vector<double>& wait_ms = report.wait_ms;
  std::size_t dropped = 0, consecutive_dropped = 0;
  std::string failure;  // set: the replay gives up
  WallClock::time_point pace_start;
  ros::Time pace_first;
  for (std::size_t i = 0; i < items.size() && ros::ok() && failure.empty(); ++i) {
    const Item& item = items[i];
    const ros::Time t = item.time;
    publishClock(t);
    if (item.kind == Kind::kStatic || item.kind == Kind::kTf) {
      const auto msg = item.message->instantiate<tf2_msgs::TFMessage>();
      if (!msg) continue;
      if (item.kind == Kind::kTf) {
        tf_pub.publish(msg);
      } else {
        for (const auto& tr : msg->transforms) statics[tr.child_frame_id] = tr;
        tf2_msgs::TFMessage all;
        for (const auto& [child, tr] : statics) all.transforms.push_back(tr);
        static_pub.publish(all);
      }
    } else if (item.kind == Kind::kOdom) {
      if (const auto msg = item.message->instantiate<nav_msgs::Odometry>()) odom_pub.publish(msg);
    } else {
      const auto msg = item.message->instantiate<sensor_msgs::LaserScan>();
      if (!msg) continue;
      msg->header.frame_id = withoutSlash(msg->header.frame_id);
      const ros::Time stamp = msg->header.stamp;
      scan_stamps.push_back(stamp);
      const ros::Time limit =
          i + 1 < items.size() ? items[i + 1].time : ros_time::addClamped(t, 3600.0);
      // While waiting: every 10 ms 1 ms of sim time; every 0.5 s a probe of the Slam's service
      // (a dead manager still has its registrations in the master, the probe's connection
      // fails at once).
      auto last_probe = WallClock::now();
      bool slam_gone = false;
      auto idle = [&]() {
        const ros::Time next = ros_time::addClamped(clock, 0.001);
        if (next < limit) publishClock(next);
        if (secondsSince(last_probe) >= 0.5) {
          last_probe = WallClock::now();
          slam_gone = !ros::service::exists(p.save_map_service, false);
        }
        return !slam_gone;
      };
      if (p.max_rate > 0.0) {  // a robot's pace: the scan not before its time at max_rate
        if (scan_stamps.size() == 1) {
          pace_start = WallClock::now();
          pace_first = stamp;
        }
        std::this_thread::sleep_until(
            pace_start +
            std::chrono::duration_cast<WallClock::duration>(
                std::chrono::duration<double>((stamp - pace_first).toSec() / p.max_rate)));
      }
      const auto t0 = WallClock::now();
      scan_pub.publish(msg);
      const bool ok = results.waitForPose(stamp, p.result_timeout, idle);
      wait_ms.push_back(secondsSince(t0) * 1e3);
      got_result.push_back(ok);
      if (ok) {
        consecutive_dropped = 0;
        continue;
      }
      ++dropped;
      ++consecutive_dropped;
      const std::size_t results_so_far = scan_stamps.size() - dropped;
      char text[600];
      if (slam_gone) {
        std::snprintf(text, sizeof text,
                      "the Slam is gone: %s does not answer (did the nodelet manager die? see "
                      "its log); %zu of %zu scans sent had a result",
                      p.save_map_service.c_str(), results_so_far, scan_stamps.size());
        failure = text;
      } else if (consecutive_dropped >= static_cast<std::size_t>(p.give_up_after)) {
        std::snprintf(text, sizeof text,
                      "no result for %zu consecutive scans (give_up_after %d, result_timeout "
                      "%.1f s); %zu of %zu scans sent had a result%s",
                      consecutive_dropped, p.give_up_after, p.result_timeout, results_so_far,
                      scan_stamps.size(),
                      results_so_far == 0
                          ? " (is the Slam waiting for odometry the bag does not have? then "
                            "use_odometry:=false; does the bag have tf from the base frame to the "
                            "laser frame?)"
                          : "");
        failure = text;
      } else if (ros::ok()) {
        ROS_WARN(
            "bag_player: no pose for the scan stamped %.6f within %.1f s: dropped (%zu so far, "
            "%zu in a row)",
            stamp.toSec(), p.result_timeout, dropped, consecutive_dropped);
      }
    }
  }
  const double replay_s = secondsSince(replay_start);
  const std::size_t results_received =
      static_cast<std::size_t>(std::count(got_result.begin(), got_result.end(), true));
  report.sent = scan_stamps.size();
  report.results = results_received;
  report.dropped = dropped;
  report.replay_s = replay_s;
  if (!failure.empty()) return fail(failure);
  if (!ros::ok()) return fail("shut down during the replay");

  // The final trajectory: exactly the stamps of the scans that got a result.
  std::multiset<ros::Time> expected;
  for (std::size_t k = 0; k < scan_stamps.size(); ++k)
    if (got_result[k]) expected.insert(scan_stamps[k]);
  bool ok = dropped == 0 && scan_stamps.size() == scans_in_bag;
  std::vector<std::string> problems;
  if (dropped > 0) problems.push_back(std::to_string(dropped) + " scans without a result");
  std::vector<std::string> written;
  nav_msgs::Path::ConstPtr path =
      results.waitForTrajectory(expected, dropped == 0, p.result_timeout + 5.0);
  io::writeTum(out + "/published.tum", results.published(scan_stamps));
  written.push_back("published.tum");
  if (path && !p.optimize_service.empty()) {
    std::vector<io::StampedPose> online;
    for (const auto& ps : path->poses)
      online.push_back({conv::toSeconds(ps.header.stamp), conv::fromPoseMsg(ps.pose)});
    io::writeTum(out + "/online.tum", online);
    written.push_back("online.tum");
  }
  if (path && !p.optimize_service.empty() && !optimizeRun(nh, p, results, report, path)) {
    problems.push_back(report.optimize_problem);
    ok = false;
  }
  if (!path) {
    ROS_ERROR("bag_player: no trajectory with the %zu scans' stamps arrived", expected.size());
    problems.push_back("no trajectory with the scans' stamps arrived");
    ok = false;
  } else {
    std::multimap<ros::Time, core::Pose2> by_stamp;
    for (const auto& ps : path->poses)
      by_stamp.emplace(ps.header.stamp, conv::fromPoseMsg(ps.pose));
    std::vector<io::StampedPose> tum;
    if (p.whole_trajectory)
      for (const auto& ps : path->poses)
        tum.push_back({conv::toSeconds(ps.header.stamp), conv::fromPoseMsg(ps.pose)});
    for (std::size_t k = 0; k < scan_stamps.size() && !p.whole_trajectory; ++k) {
      if (!got_result[k]) continue;  // no line: the scan was dropped (reported above)
      const auto it = by_stamp.find(scan_stamps[k]);  // there: the path holds every such stamp
      tum.push_back({conv::toSeconds(it->first), it->second});
      by_stamp.erase(it);  // equal stamps: in order
    }
    io::writeTum(out + "/trajectory.tum", tum);
    written.push_back("trajectory.tum");
  }

  // map.pgm + map.yaml from the final occupancy grid.
  const nav_msgs::OccupancyGrid::ConstPtr grid = results.finalMap(p.map_settle);
  if (grid && grid->info.width > 0 && grid->info.height > 0) {
    const std::vector<std::int8_t> cells(grid->data.begin(), grid->data.end());
    io::writeMapServerMap(out + "/map.pgm", out + "/map.yaml", cells,
                          static_cast<int>(grid->info.width), static_cast<int>(grid->info.height),
                          shortestDecimal(grid->info.resolution), grid->info.origin.position.x,
                          grid->info.origin.position.y);
    written.push_back("map.pgm");
    written.push_back("map.yaml");
  } else {
    ROS_ERROR("bag_player: no occupancy grid on 'map': map.pgm/map.yaml not written");
    problems.push_back("no occupancy grid on 'map'");
    ok = false;
  }

  // The map file, written by the Slam nodelet itself.
  SaveMap save;
  save.request.path = out + "/map";
  if (!ros::service::call(p.save_map_service, save) || !save.response.success) {
    ROS_ERROR("bag_player: %s failed: %s", p.save_map_service.c_str(),
              save.response.message.c_str());
    problems.push_back(p.save_map_service + " failed: " + save.response.message);
    ok = false;
  } else {
    written.push_back("map");
  }

  report.wall_s = secondsSince(replay_start);
  report.ok = ok;
  for (const std::string& problem : problems)
    report.reason += (report.reason.empty() ? "" : "; ") + problem;
  writeReport(out, p, report);
  written.push_back("replay.json");
  std::vector<double> sorted = wait_ms;
  std::sort(sorted.begin(), sorted.end());
  auto quantile = [&](double q) {
    return sorted.empty() ? 0.0 : sorted[static_cast<std::size_t>(q * (sorted.size() - 1))];
  };
  std::string files;
  for (const std::string& f : written) files += (files.empty() ? "" : ",") + f;
  std::printf(
      "bag_player: %zu scans, %zu sent, %zu results, %zu dropped; bag %.1f s replayed in %.2f s "
      "wall (real-time factor %.0f); result wait median %.2f ms, p99 %.2f ms; wrote %s/{%s}%s\n",
      scans_in_bag, scan_stamps.size(), results_received, dropped, report.bag_s, replay_s,
      replay_s > 0.0 ? report.bag_s / replay_s : 0.0, quantile(0.5), quantile(0.99), out.c_str(),
      files.c_str(), ok ? "" : " (INCOMPLETE, see the errors above)");
  std::fflush(stdout);
  return ok ? 0 : 1;
}

}  // namespace
}  // namespace sparse_nav::bag_player

int main(int argc, char** argv) {
  ros::init(argc, argv, "bag_player");
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress lines as they happen, also into a file
  int code = 1;
  try {
    code = sparse_nav::bag_player::run();
  } catch (const std::exception& e) {
    ROS_ERROR("bag_player: failed: %s", e.what());
  }
  ros::shutdown();
  return code;
}
