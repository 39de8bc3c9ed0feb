// carmen_to_bag: a CARMEN (or CoreSLAM exp1) log as a rosbag, written with the rosbag_storage
// API (no roscore). Per scan, at the scan's stamp:
//   /tf         odom_frame -> base_frame from the log's *odometry* fields (never the logged,
//               corrected pose: that is the reference trajectory),
//   ODOM_TOPIC  nav_msgs/Odometry with the same pose (twist unknown: zero, covariance zero),
//   SCAN_TOPIC  sensor_msgs/LaserScan in laser_frame (ros_conversions::toLaserScanMsg: the
//               reader's beam angles, max-range readings kept as >= range_max);
// and once (again if it changes) /tf_static base_frame -> laser_frame from the log's laser
// mounting (PARAM robot_frontlaser_offset, or the ROBOTLASER1 laser pose).
//
// Record times are the scan stamps made monotonic (a log's stamps may step back a little:
// Intel's do four times, by up to 0.86 s), so the bag plays the scans in log order while each
// header keeps the log's stamp. A log whose stamps repeat (some CARMEN logs print them with six
// digits, "1.13486e+09": csail's 406 scans share 2 stamps) is refused: tf keeps one odometry pose
// per stamp and the Slam one scan, so such a bag maps nothing sensible; --rate HZ restamps the
// scans evenly from the first one's stamp instead. The bag is written next to OUT.bag and renamed
// at the end, so a failed run never leaves a half-written OUT.bag. Exit codes: 0 ok, 1 failed, 2
// bad usage or unreadable input (one line on stderr).

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "../sparse_nav_offline/args.hpp"
#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/log_reader.hpp"
#include "sparse_nav/ros/atomic_bag.hpp"
#include "sparse_nav/ros/conversions.hpp"
#include "sparse_nav/ros/scan_messages.hpp"

namespace sparse_nav::carmen_to_bag {
namespace {

namespace conv = ros_conversions;
using offline::Args;
using offline::UsageError;

constexpr const char* kProgram = "carmen_to_bag";
constexpr const char* kUsage =
    "Usage: carmen_to_bag LOG OUT.bag [options]\n"
    "Writes a CARMEN (.log/.clf, gzip too) or CoreSLAM exp1 log as a rosbag: LaserScan, \n"
    "Odometry, /tf odom -> base_link (from the log's odometry fields only) and /tf_static\n"
    "base_link -> laser (the log's laser mounting). No roscore needed.\n"
    "    --max-scans N      only the first N scans (default: all)\n"
    "    --time-offset S    seconds added to every stamp (default 0; ROS stamps must be > 0,\n"
    "                       e.g. -32.9058 brings the Intel log's first stamp, 32.9068 s, to 1 ms)\n"
    "    --start-at S       shift every stamp so that the first scan's is S (> 0), e.g. 0.001;\n"
    "                       instead of --time-offset\n"
    "    --rate HZ          stamp scan k at first + k / HZ instead of the log's stamps (for a\n"
    "                       log whose stamps repeat: refused without it)\n"
    "    --scan-topic T     (default /scan)\n"
    "    --odom-topic T     (default /odom)\n"
    "    --laser-frame F    (default laser)\n"
    "    --base-frame F     (default base_link)\n"
    "    --odom-frame F     (default odom)\n"
    "    --quiet            no summary on stdout\n"
    "Exit codes: 0 ok, 1 failed, 2 bad usage or unreadable input.\n";

struct Options {
  std::string log, bag;
  std::size_t max_scans = std::numeric_limits<std::size_t>::max();
  double time_offset = 0.0;
  std::optional<double> start_at;  ///< --start-at: the offset is taken from the first stamp
  std::optional<double> rate;      ///< --rate: scans restamped evenly (Hz)
  std::string scan_topic, odom_topic, laser_frame, base_frame, odom_frame;
  bool quiet = false;
};

Options parseOptions(const std::vector<std::string>& argv, bool& help) {
  const Args args(argv,
                  {{"--max-scans", true},
                   {"--time-offset", true},
                   {"--start-at", true},
                   {"--rate", true},
                   {"--scan-topic", true},
                   {"--odom-topic", true},
                   {"--laser-frame", true},
                   {"--base-frame", true},
                   {"--odom-frame", true},
                   {"--quiet", false}},
                  {"LOG", "OUT.bag"});
  help = args.help();
  Options o;
  if (help) return o;
  o.log = args.positional()[0];
  o.bag = args.positional()[1];
  if (args.has("--max-scans")) {
    const double n = args.number("--max-scans", 0.0);
    if (!(n >= 1.0) || n != std::floor(n))
      throw UsageError("--max-scans must be a whole number >= 1");
    o.max_scans = static_cast<std::size_t>(n);
  }
  o.time_offset = args.number("--time-offset", 0.0);
  if (!std::isfinite(o.time_offset)) throw UsageError("--time-offset must be a finite number");
  if (args.has("--start-at")) {
    if (args.has("--time-offset"))
      throw UsageError("--start-at and --time-offset are mutually exclusive");
    const double s = args.number("--start-at", 0.0);
    if (!(s > 0.0) || !(s < 4e9)) throw UsageError("--start-at must be in (0, 4e9) s");
    o.start_at = s;
  }
  if (args.has("--rate")) {
    const double hz = args.number("--rate", 0.0);
    if (!(hz > 0.0) || !(hz <= 1e4)) throw UsageError("--rate must be in (0, 10000] Hz");
    o.rate = hz;
  }
  o.scan_topic = args.value("--scan-topic", "/scan");
  o.odom_topic = args.value("--odom-topic", "/odom");
  o.laser_frame = args.value("--laser-frame", "laser");
  o.base_frame = args.value("--base-frame", "base_link");
  o.odom_frame = args.value("--odom-frame", "odom");
  o.quiet = args.has("--quiet");
  for (const auto& [name, value] :
       {std::pair<const char*, const std::string&>{"--scan-topic", o.scan_topic},
        {"--odom-topic", o.odom_topic},
        {"--laser-frame", o.laser_frame},
        {"--base-frame", o.base_frame},
        {"--odom-frame", o.odom_frame}})
    if (value.empty()) throw UsageError(std::string(name) + " must not be empty");
  if (o.laser_frame == o.base_frame || o.base_frame == o.odom_frame ||
      o.laser_frame == o.odom_frame)
    throw UsageError("--laser-frame, --base-frame and --odom-frame must differ");
  if (o.scan_topic == o.odom_topic) throw UsageError("--scan-topic and --odom-topic must differ");
  return o;
}

geometry_msgs::TransformStamped stampedTransform(const ros::Time& stamp, const std::string& parent,
                                                 const std::string& child,
                                                 const core::Pose2& pose) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform = conv::toTransformMsg(pose);
  return t;
}

struct Summary {
  std::size_t scans = 0, odometry = 0, mountings = 0;
  double first = 0.0, last = 0.0;
  core::Pose2 laser_in_base;
  std::string format;
};

Summary convert(const Options& o, rosbag::Bag& bag) {
  Summary s;
  auto reader = io::openLog(o.log);
  s.format = reader->formatName();
  io::LogRecord record;
  std::optional<core::Pose2> mounting;
  ros::Time record_time;  // monotonic
  double offset = o.time_offset;
  double first_stamp = 0.0, previous = 0.0;
  std::size_t repeated = 0;  ///< scans with the stamp of the scan before
  while (s.scans < o.max_scans && reader->next(record)) {
    if (s.scans == 0) first_stamp = record.scan.stamp;
    if (s.scans == 0 && o.start_at) offset = *o.start_at - record.scan.stamp;
    const double logged =
        o.rate ? first_stamp + static_cast<double>(s.scans) / *o.rate : record.scan.stamp;
    if (s.scans > 0 && logged == previous) ++repeated;
    previous = logged;
    const double t = logged + offset;
    // ros::Time cannot hold negative times, and 0 means "no time" to tf and to use_sim_time
    // (a stamp under 1 ns would round to it).
    const ros::Time stamp = conv::toRosTime(t);
    if (!(t > 0.0) || !std::isfinite(t) || t > 4e9 || stamp.isZero())
      throw core::InputError(o.log + ":" + std::to_string(record.line) + ": stamp " +
                             std::to_string(t) +
                             " s is not a valid ROS time (> 0); shift it with --time-offset or "
                             "--start-at");
    if (stamp > record_time) record_time = stamp;
    if (s.scans == 0) s.first = t;
    s.last = std::max(s.last, t);

    const core::Pose2& m = record.scan.laser_in_base;
    if (!mounting || mounting->x != m.x || mounting->y != m.y || mounting->yaw != m.yaw) {
      tf2_msgs::TFMessage tf_static;
      tf_static.transforms.push_back(stampedTransform(stamp, o.base_frame, o.laser_frame, m));
      bag.write("/tf_static", record_time, tf_static);
      mounting = m;
      ++s.mountings;
      s.laser_in_base = m;
    }
    // Only the odometry fields: record.logged_pose is the reference and never goes in the bag.
    if (record.has_odometry) {
      tf2_msgs::TFMessage tf;
      tf.transforms.push_back(stampedTransform(stamp, o.odom_frame, o.base_frame, record.odometry));
      bag.write("/tf", record_time, tf);
      nav_msgs::Odometry odom;
      odom.header.stamp = stamp;
      odom.header.frame_id = o.odom_frame;
      odom.child_frame_id = o.base_frame;
      odom.pose.pose = conv::toPoseMsg(record.odometry);
      bag.write(o.odom_topic, record_time, odom);
      ++s.odometry;
    }
    core::LaserScan scan = record.scan;
    scan.stamp = t;
    bag.write(o.scan_topic, record_time, conv::toLaserScanMsg(scan, o.laser_frame));
    ++s.scans;
  }
  if (s.scans == 0) throw core::InputError(o.log + ": the log holds no scans");
  // A few repeats (a logger hiccup) are harmless; many mean the stamps are too coarse.
  if (repeated > 2 && repeated * 100 > s.scans)
    throw core::InputError(o.log + ": " + std::to_string(repeated) + " of " +
                           std::to_string(s.scans) +
                           " scans repeat the stamp of the scan before (the log's stamps have "
                           "too few digits?); tf and the Slam need distinct stamps: restamp "
                           "the scans with --rate HZ");
  return s;
}

int fail(int code, const std::string& message) {
  std::string line = message;
  std::replace(line.begin(), line.end(), '\n', ' ');
  std::cerr << kProgram << ": " << line << std::endl;
  return code;
}

int run(const std::vector<std::string>& argv) {
  bool help = false;
  Options o;
  try {
    o = parseOptions(argv, help);
  } catch (const UsageError& e) {
    return fail(2, std::string(e.what()) + " (try '" + kProgram + " --help')");
  }
  if (help) {
    std::cout << kUsage;
    return 0;
  }
  try {
    Summary s;
    ros_io::writeBagAtomically(o.bag, [&](rosbag::Bag& bag) { s = convert(o, bag); });
    if (!o.quiet)
      std::printf(
          "%s (%s): %zu scans (%zu with odometry), %.3f .. %.3f s; laser at (%.3f, %.3f, %.3f) "
          "in %s%s -> %s\n",
          o.log.c_str(), s.format.c_str(), s.scans, s.odometry, s.first, s.last, s.laser_in_base.x,
          s.laser_in_base.y, s.laser_in_base.yaw, o.base_frame.c_str(),
          s.mountings > 1 ? " (changes during the log)" : "", o.bag.c_str());
    return 0;
  } catch (const core::InputError& e) {
    return fail(2, e.what());
  } catch (const std::exception& e) {
    return fail(1, std::string("failed: ") + e.what());
  }
}

}  // namespace
}  // namespace sparse_nav::carmen_to_bag

int main(int argc, char** argv) {
  return sparse_nav::carmen_to_bag::run(std::vector<std::string>(argv + 1, argv + argc));
}
