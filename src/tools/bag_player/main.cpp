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

#include "replay.hpp"
#include "results.hpp"

namespace sparse_nav::bag_player {
namespace {

/// One replay, in its stages: open (the output directory, the bag, what its tf holds), wait for
/// the pipeline, replay every item with flow control, collect the results. Each stage returns
/// false once the replay has given up (fail() wrote replay.json and said why).
class Replay {
 public:
  explicit Replay(Params p) : p_(std::move(p)) {}

  int run() {
    if (!open() || !waitForPipeline() || !replayItems()) return 1;
    return collect() ? 0 : 1;
  }

 private:
  /// The output directory first, so that every later failure is in replay.json; an old
  /// replay.json goes now, so that a script never reads the previous run's. Then the bag.
  bool open() {
    std::error_code ec;
    std::filesystem::create_directories(p_.out, ec);
    if (!std::filesystem::is_directory(p_.out, ec)) {
      ROS_ERROR("bag_player: cannot create output directory %s", p_.out.c_str());
      return false;
    }
    out_ = std::filesystem::absolute(p_.out).string();
    std::filesystem::remove(out_ + "/replay.json", ec);
    started_ = WallClock::now();
    try {
      bag_.open(p_.bag, rosbag::bagmode::Read);
      view_ = std::make_unique<rosbag::View>(bag_);
      items_ = readItems(*view_, p_);
    } catch (const rosbag::BagException& e) {
      return fail(p_.bag + ": not a readable rosbag: " + e.what());
    }
    if (p_.first_scan > 0 || p_.scan_count >= 0) items_ = scanRange(items_, p_);
    scans_in_bag_ = static_cast<std::size_t>(std::count_if(
        items_.begin(), items_.end(), [](const Item& i) { return i.kind == Kind::kScan; }));
    report_.scans_in_bag = scans_in_bag_;
    if (scans_in_bag_ == 0)
      return fail(p_.bag + " has no sensor_msgs/LaserScan on '" + p_.scan_topic + "'");
    report_.bag_s = ros_time::secondsBetween(items_.front().time, items_.back().time);
    inspectTf();
    return true;
  }

  /// What the bag's tf holds: a bag without any tf for its laser frame (the scan_tools demo
  /// bags) gets an identity base_frame -> laser, as sparse_nav_offline map assumes for such
  /// bags; a leading '/' on the scan's frame is dropped (tf2 rejects it), as the offline tool
  /// does.
  void inspectTf() {
    std::set<std::string> tf_children;
    bool odometry_edge = false;
    std::string laser_frame;
    for (const Item& item : items_) {
      if (item.kind == Kind::kScan && laser_frame.empty()) {
        if (const auto scan = item.message->instantiate<sensor_msgs::LaserScan>())
          laser_frame = withoutSlash(scan->header.frame_id);
      }
      if (item.kind != Kind::kTf && item.kind != Kind::kStatic) continue;
      if (const auto msg = item.message->instantiate<tf2_msgs::TFMessage>())
        for (const auto& t : msg->transforms) {
          tf_children.insert(withoutSlash(t.child_frame_id));
          odometry_edge |= withoutSlash(t.header.frame_id) == p_.odom_frame &&
                           withoutSlash(t.child_frame_id) == p_.base_frame;
        }
    }
    if (!laser_frame.empty() && laser_frame != p_.base_frame && !tf_children.count(laser_frame)) {
      ROS_WARN(
          "bag_player: the bag has no tf for the laser frame '%s': publishing an identity %s -> "
          "%s (the laser at the base origin), as sparse_nav_offline map assumes",
          laser_frame.c_str(), p_.base_frame.c_str(), laser_frame.c_str());
      geometry_msgs::TransformStamped t;
      t.header.stamp = items_.front().time;
      t.header.frame_id = p_.base_frame;
      t.child_frame_id = laser_frame;
      t.transform.rotation.w = 1.0;
      assumed_mounting_ = t;
    }
    if (p_.use_odometry && !odometry_edge)
      ROS_WARN(
          "bag_player: the bag has no tf %s -> %s: with use_odometry true the Slam waits for "
          "odometry and every scan will be dropped; for a bag without odometry pass "
          "use_odometry:=false",
          p_.odom_frame.c_str(), p_.base_frame.c_str());
  }

  /// Advertises and subscribes, then waits for the pipeline: a scan subscriber (LaserBridge),
  /// tf and clock subscribers, a pose publisher (Slam) and the save service.
  bool waitForPipeline() {
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    tf_pub_ = nh_.advertise<tf2_msgs::TFMessage>("/tf", 1000);
    static_pub_ = nh_.advertise<tf2_msgs::TFMessage>("/tf_static", 10, true);
    scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("scan", 100);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 1000);
    pose_sub_ = nh_.subscribe("pose", 100, &Results::onPose, &results_);
    trajectory_sub_ = nh_.subscribe("trajectory", 2, &Results::onTrajectory, &results_);
    map_sub_ = nh_.subscribe("map", 2, &Results::onMap, &results_);
    spinner_.start();
    // The clock never publishes 0 ("no clock yet" to roscpp) and never goes backwards (tf
    // listeners clear their buffer on a jump back).
    clock_ = std::max(items_.front().time, ros::Time(0, 1));
    const auto start_wait = WallClock::now();
    while (ros::ok() && (scan_pub_.getNumSubscribers() == 0 || tf_pub_.getNumSubscribers() == 0 ||
                         clock_pub_.getNumSubscribers() == 0 || pose_sub_.getNumPublishers() == 0 ||
                         !ros::service::exists(p_.save_map_service, false))) {
      if (secondsSince(start_wait) > p_.start_timeout) {
        char text[400];
        std::snprintf(text, sizeof text,
                      "the pipeline did not come up within %.0f s (subscribers: scan %u, /tf %u, "
                      "/clock %u; pose publishers %u; service %s %s)",
                      p_.start_timeout, scan_pub_.getNumSubscribers(), tf_pub_.getNumSubscribers(),
                      clock_pub_.getNumSubscribers(), pose_sub_.getNumPublishers(),
                      p_.save_map_service.c_str(),
                      ros::service::exists(p_.save_map_service, false) ? "up" : "missing");
        return fail(text);
      }
      publishClock(clock_);
      ros::WallDuration(0.05).sleep();
    }
    if (!ros::ok()) return fail("shut down before the replay started");
    ROS_INFO("bag_player: %s: %zu scans, pipeline up after %.1f s; replaying", p_.bag.c_str(),
             scans_in_bag_, secondsSince(start_wait));
    return true;
  }

  void publishClock(const ros::Time& t) {
    if (t > clock_) clock_ = t;
    rosgraph_msgs::Clock msg;
    msg.clock = clock_;
    clock_pub_.publish(msg);
  }

  /// Everything recorded up to a scan's record time before the scan; each scan waits for its
  /// pose (flow control).
  bool replayItems() {
    replay_start_ = WallClock::now();
    if (assumed_mounting_) {
      statics_[assumed_mounting_->child_frame_id] = *assumed_mounting_;
      tf2_msgs::TFMessage all;
      all.transforms.push_back(*assumed_mounting_);
      static_pub_.publish(all);
    }
    for (std::size_t i = 0; i < items_.size() && ros::ok() && failure_.empty(); ++i) {
      const Item& item = items_[i];
      publishClock(item.time);
      if (item.kind == Kind::kStatic || item.kind == Kind::kTf) {
        const auto msg = item.message->instantiate<tf2_msgs::TFMessage>();
        if (!msg) continue;
        if (item.kind == Kind::kTf) {
          tf_pub_.publish(msg);
        } else {
          for (const auto& tr : msg->transforms) statics_[tr.child_frame_id] = tr;
          tf2_msgs::TFMessage all;
          for (const auto& [child, tr] : statics_) all.transforms.push_back(tr);
          static_pub_.publish(all);
        }
      } else if (item.kind == Kind::kOdom) {
        if (const auto msg = item.message->instantiate<nav_msgs::Odometry>())
          odom_pub_.publish(msg);
      } else {
        replayScan(i);
      }
    }
    replay_s_ = secondsSince(replay_start_);
    results_received_ =
        static_cast<std::size_t>(std::count(got_result_.begin(), got_result_.end(), true));
    report_.sent = scan_stamps_.size();
    report_.results = results_received_;
    report_.dropped = dropped_;
    report_.replay_s = replay_s_;
    if (!failure_.empty()) return fail(failure_);
    if (!ros::ok()) return fail("shut down during the replay");
    return true;
  }

  /// Publishes scan item i and waits for its pose; sets failure_ when the replay must give up.
  void replayScan(std::size_t i) {
    const auto msg = items_[i].message->instantiate<sensor_msgs::LaserScan>();
    if (!msg) return;
    msg->header.frame_id = withoutSlash(msg->header.frame_id);
    const ros::Time stamp = msg->header.stamp;
    scan_stamps_.push_back(stamp);
    const ros::Time limit =
        i + 1 < items_.size() ? items_[i + 1].time : ros_time::addClamped(items_[i].time, 3600.0);
    // While waiting: every 10 ms 1 ms of sim time; every 0.5 s a probe of the Slam's service
    // (a dead manager still has its registrations in the master, the probe's connection
    // fails at once).
    auto last_probe = WallClock::now();
    bool slam_gone = false;
    auto idle = [&]() {
      const ros::Time next = ros_time::addClamped(clock_, 0.001);
      if (next < limit) publishClock(next);
      if (secondsSince(last_probe) >= 0.5) {
        last_probe = WallClock::now();
        slam_gone = !ros::service::exists(p_.save_map_service, false);
      }
      return !slam_gone;
    };
    if (p_.max_rate > 0.0) {  // a robot's pace: the scan not before its time at max_rate
      if (scan_stamps_.size() == 1) {
        pace_start_ = WallClock::now();
        pace_first_ = stamp;
      }
      std::this_thread::sleep_until(
          pace_start_ +
          std::chrono::duration_cast<WallClock::duration>(
              std::chrono::duration<double>((stamp - pace_first_).toSec() / p_.max_rate)));
    }
    const auto t0 = WallClock::now();
    scan_pub_.publish(msg);
    const bool ok = results_.waitForPose(stamp, p_.result_timeout, idle);
    report_.wait_ms.push_back(secondsSince(t0) * 1e3);
    got_result_.push_back(ok);
    if (ok) {
      consecutive_dropped_ = 0;
      return;
    }
    ++dropped_;
    ++consecutive_dropped_;
    const std::size_t results_so_far = scan_stamps_.size() - dropped_;
    char text[600];
    if (slam_gone) {
      std::snprintf(text, sizeof text,
                    "the Slam is gone: %s does not answer (did the nodelet manager die? see "
                    "its log); %zu of %zu scans sent had a result",
                    p_.save_map_service.c_str(), results_so_far, scan_stamps_.size());
      failure_ = text;
    } else if (consecutive_dropped_ >= static_cast<std::size_t>(p_.give_up_after)) {
      std::snprintf(text, sizeof text,
                    "no result for %zu consecutive scans (give_up_after %d, result_timeout "
                    "%.1f s); %zu of %zu scans sent had a result%s",
                    consecutive_dropped_, p_.give_up_after, p_.result_timeout, results_so_far,
                    scan_stamps_.size(),
                    results_so_far == 0
                        ? " (is the Slam waiting for odometry the bag does not have? then "
                          "use_odometry:=false; does the bag have tf from the base frame to the "
                          "laser frame?)"
                        : "");
      failure_ = text;
    } else if (ros::ok()) {
      ROS_WARN(
          "bag_player: no pose for the scan stamped %.6f within %.1f s: dropped (%zu so far, "
          "%zu in a row)",
          stamp.toSec(), p_.result_timeout, dropped_, consecutive_dropped_);
    }
  }

  /// Writes the trajectories (published, online, final), map.pgm/.yaml, the map file (by the
  /// Slam) and replay.json; false when any is missing.
  bool collect() {
    // The final trajectory: exactly the stamps of the scans that got a result.
    std::multiset<ros::Time> expected;
    for (std::size_t k = 0; k < scan_stamps_.size(); ++k)
      if (got_result_[k]) expected.insert(scan_stamps_[k]);
    bool ok = dropped_ == 0 && scan_stamps_.size() == scans_in_bag_;
    if (dropped_ > 0) problems_.push_back(std::to_string(dropped_) + " scans without a result");
    nav_msgs::Path::ConstPtr path =
        results_.waitForTrajectory(expected, dropped_ == 0, p_.result_timeout + 5.0);
    io::writeTum(out_ + "/published.tum", results_.published(scan_stamps_));
    written_.emplace_back("published.tum");
    if (path && !p_.optimize_service.empty()) {
      std::vector<io::StampedPose> online;
      for (const auto& ps : path->poses)
        online.push_back({conv::toSeconds(ps.header.stamp), conv::fromPoseMsg(ps.pose)});
      io::writeTum(out_ + "/online.tum", online);
      written_.emplace_back("online.tum");
    }
    if (path && !p_.optimize_service.empty() && !optimizeRun(nh_, p_, results_, report_, path)) {
      problems_.push_back(report_.optimize_problem);
      ok = false;
    }
    ok = writeTrajectory(path) && ok;
    ok = writeGrid() && ok;
    ok = saveMapFile() && ok;
    report_.wall_s = secondsSince(replay_start_);
    report_.ok = ok;
    for (const std::string& problem : problems_)
      report_.reason += (report_.reason.empty() ? "" : "; ") + problem;
    writeReport(out_, p_, report_);
    written_.emplace_back("replay.json");
    printSummary(ok);
    return ok;
  }

  /// trajectory.tum: one line per scan with a result, bag order (every pose of the final
  /// trajectory with whole_trajectory).
  bool writeTrajectory(const nav_msgs::Path::ConstPtr& path) {
    if (!path) {
      ROS_ERROR("bag_player: no trajectory with the scans' stamps arrived");
      problems_.emplace_back("no trajectory with the scans' stamps arrived");
      return false;
    }
    std::multimap<ros::Time, core::Pose2> by_stamp;
    for (const auto& ps : path->poses)
      by_stamp.emplace(ps.header.stamp, conv::fromPoseMsg(ps.pose));
    std::vector<io::StampedPose> tum;
    if (p_.whole_trajectory)
      for (const auto& ps : path->poses)
        tum.push_back({conv::toSeconds(ps.header.stamp), conv::fromPoseMsg(ps.pose)});
    for (std::size_t k = 0; k < scan_stamps_.size() && !p_.whole_trajectory; ++k) {
      if (!got_result_[k]) continue;  // no line: the scan was dropped (reported above)
      const auto it = by_stamp.find(scan_stamps_[k]);  // there: the path holds every such stamp
      tum.push_back({conv::toSeconds(it->first), it->second});
      by_stamp.erase(it);  // equal stamps: in order
    }
    io::writeTum(out_ + "/trajectory.tum", tum);
    written_.emplace_back("trajectory.tum");
    return true;
  }

  /// map.pgm + map.yaml from the final occupancy grid.
  bool writeGrid() {
    const nav_msgs::OccupancyGrid::ConstPtr grid = results_.finalMap(p_.map_settle);
    if (!grid || grid->info.width == 0 || grid->info.height == 0) {
      ROS_ERROR("bag_player: no occupancy grid on 'map': map.pgm/map.yaml not written");
      problems_.emplace_back("no occupancy grid on 'map'");
      return false;
    }
    const std::vector<std::int8_t> cells(grid->data.begin(), grid->data.end());
    io::writeMapServerMap(out_ + "/map.pgm", out_ + "/map.yaml", cells,
                          static_cast<int>(grid->info.width), static_cast<int>(grid->info.height),
                          shortestDecimal(grid->info.resolution), grid->info.origin.position.x,
                          grid->info.origin.position.y);
    written_.emplace_back("map.pgm");
    written_.emplace_back("map.yaml");
    return true;
  }

  /// The map file, written by the Slam nodelet itself.
  bool saveMapFile() {
    SaveMap save;
    save.request.path = out_ + "/map";
    if (!ros::service::call(p_.save_map_service, save) || !save.response.success) {
      ROS_ERROR("bag_player: %s failed: %s", p_.save_map_service.c_str(),
                save.response.message.c_str());
      problems_.push_back(p_.save_map_service + " failed: " + save.response.message);
      return false;
    }
    written_.emplace_back("map");
    return true;
  }

  void printSummary(bool ok) {
    std::vector<double> sorted = report_.wait_ms;
    std::sort(sorted.begin(), sorted.end());
    auto quantile = [&](double q) {
      return sorted.empty() ? 0.0 : sorted[static_cast<std::size_t>(q * (sorted.size() - 1))];
    };
    std::string files;
    for (const std::string& f : written_) files += (files.empty() ? "" : ",") + f;
    std::printf(
        "bag_player: %zu scans, %zu sent, %zu results, %zu dropped; bag %.1f s replayed in %.2f "
        "s wall (real-time factor %.0f); result wait median %.2f ms, p99 %.2f ms; wrote "
        "%s/{%s}%s\n",
        scans_in_bag_, scan_stamps_.size(), results_received_, dropped_, report_.bag_s, replay_s_,
        replay_s_ > 0.0 ? report_.bag_s / replay_s_ : 0.0, quantile(0.5), quantile(0.99),
        out_.c_str(), files.c_str(), ok ? "" : " (INCOMPLETE, see the errors above)");
    std::fflush(stdout);
  }

  /// Gives up: replay.json with "ok": false and the reason, and a line on stdout. Returns false.
  bool fail(const std::string& reason) {
    ROS_ERROR("bag_player: giving up: %s", reason.c_str());
    report_.ok = false;
    report_.reason = reason;
    report_.wall_s = secondsSince(started_);
    try {
      writeReport(out_, p_, report_);
    } catch (const std::exception& e) {
      ROS_ERROR("bag_player: replay.json not written: %s", e.what());
    }
    std::printf(
        "bag_player: FAILED: %s (%zu scans, %zu sent, %zu results, %zu dropped; see "
        "%s/replay.json)\n",
        reason.c_str(), report_.scans_in_bag, report_.sent, report_.results, report_.dropped,
        out_.c_str());
    std::fflush(stdout);
    return false;
  }

  const Params p_;
  ros::NodeHandle nh_;
  std::string out_;
  Report report_;
  WallClock::time_point started_, replay_start_;
  rosbag::Bag bag_;  // before view_ and items_, which read from it
  std::unique_ptr<rosbag::View> view_;
  std::vector<Item> items_;
  std::size_t scans_in_bag_ = 0;
  std::optional<geometry_msgs::TransformStamped> assumed_mounting_;
  ros::Publisher clock_pub_, tf_pub_, static_pub_, scan_pub_, odom_pub_;
  Results results_;
  ros::Subscriber pose_sub_, trajectory_sub_, map_sub_;
  ros::AsyncSpinner spinner_{1};
  ros::Time clock_;
  std::map<std::string, geometry_msgs::TransformStamped> statics_;
  std::vector<ros::Time> scan_stamps_;  // bag order
  std::vector<bool> got_result_;
  std::size_t dropped_ = 0, consecutive_dropped_ = 0, results_received_ = 0;
  double replay_s_ = 0.0;
  std::string failure_;  // set: the replay gives up
  WallClock::time_point pace_start_;
  ros::Time pace_first_;
  std::vector<std::string> problems_, written_;
};

int run() {
  ros::NodeHandle pnh("~");
  Params p;
  if (!loadParams(pnh, p)) return 1;
  Replay replay(std::move(p));
  return replay.run();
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
