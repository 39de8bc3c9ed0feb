// pcd_to_bag: a folder of PCD scans (in name order, as sparse_nav_offline map3d reads it) as a
// rosbag of sensor_msgs/PointCloud2, written with the rosbag_storage API (no roscore), so that
// the 3D pipeline can be tried from a bag: `map3d OUT.bag`, or launch/slam3d.launch replaying it
// into the Slam3d nodelet. Each cloud is the file's x, y, z as float32 (the finite points, dense,
// unorganised) in --frame, stamped by --stamps (pose i = scan i; the poses are ignored) or
// evenly at --rate from --start. No tf is written: the clouds are in the sensor frame, and
// slam3d.launch publishes the sensor's mounting. The bag is written next to OUT.bag and renamed
// at the end, so a failed run never leaves a half-written bag. Exit codes: 0 ok, 1 failed, 2 bad
// usage or unreadable input (one line on stderr).

#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "../sparse_nav_offline/args.hpp"
#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/pcd.hpp"
#include "sparse_nav/io/tum.hpp"
#include "sparse_nav/ros/atomic_bag.hpp"
#include "sparse_nav/ros/cloud3_conversions.hpp"
#include "sparse_nav/ros/conversions.hpp"

namespace sparse_nav::pcd_to_bag {
namespace {

namespace conv = ros_conversions;
namespace fs = std::filesystem;
using offline::Args;
using offline::UsageError;

constexpr const char* kProgram = "pcd_to_bag";
constexpr const char* kUsage =
    "Usage: pcd_to_bag DIR OUT.bag [options]\n"
    "Writes the *.pcd files of DIR (name order) as sensor_msgs/PointCloud2 messages.\n"
    "  --topic T        topic (default cloud)\n"
    "  --frame F        frame_id of the clouds (default lidar)\n"
    "  --stamps F.tum   stamp of cloud i = line i of this TUM file (poses ignored)\n"
    "  --rate HZ        without --stamps: evenly at this rate (default 2)\n"
    "  --start S        without --stamps: the first stamp (s, default 1)\n"
    "  --max-scans N    only the first N files\n"
    "  --quiet          no summary line\n"
    "Exit codes: 0 ok, 1 failed, 2 bad usage or unreadable input.\n";

struct Options {
  std::string dir, bag, topic, frame, stamps;
  double rate = 2.0, start = 1.0;
  std::size_t max_scans = 0;  ///< 0: all
  bool quiet = false;
};

Options parseOptions(const std::vector<std::string>& argv, bool& help) {
  const Args args(argv,
                  {{"--topic", true},
                   {"--frame", true},
                   {"--stamps", true},
                   {"--rate", true},
                   {"--start", true},
                   {"--max-scans", true},
                   {"--quiet", false}},
                  {"DIR", "OUT.bag"});
  help = args.help();
  Options o;
  if (help) return o;
  o.dir = args.positional()[0];
  o.bag = args.positional()[1];
  o.topic = args.value("--topic", "cloud");
  o.frame = args.value("--frame", "lidar");
  if (o.topic.empty() || o.frame.empty()) throw UsageError("--topic and --frame must not be empty");
  o.stamps = args.value("--stamps", "");
  o.rate = args.number("--rate", o.rate);
  if (!(o.rate > 0.0) || o.rate > 1e4) throw UsageError("--rate must be in (0, 10000] Hz");
  o.start = args.number("--start", o.start);
  if (!(o.start > 0.0) || !(o.start < 4e9)) throw UsageError("--start must be in (0, 4e9) s");
  const double n = args.number("--max-scans", 0.0);
  if (n < 0.0 || n != std::floor(n) || n > 1e9)
    throw UsageError("--max-scans must be a whole number >= 0");
  o.max_scans = static_cast<std::size_t>(n);
  o.quiet = args.has("--quiet");
  return o;
}

std::vector<std::string> pcdFiles(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw core::InputError(dir + ": not a directory");
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.path().extension() == ".pcd") files.push_back(entry.path().string());
  if (ec) throw core::InputError(dir + ": " + ec.message());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw core::InputError(dir + ": no .pcd files");
  return files;
}

/// Stamp of every scan: the TUM file's, else evenly spaced. Refuses stamps that do not increase
/// (the Slam3d nodelet would take them as a time jump).
std::vector<double> scanStamps(const Options& o, std::size_t scans) {
  std::vector<double> stamps;
  if (o.stamps.empty()) {
    for (std::size_t i = 0; i < scans; ++i) stamps.push_back(o.start + i / o.rate);
    return stamps;
  }
  const std::vector<io::StampedPose3> poses = io::readTum3(o.stamps);
  if (poses.size() < scans)
    throw core::InputError(o.stamps + " has " + std::to_string(poses.size()) + " lines for " +
                           std::to_string(scans) + " scans");
  for (std::size_t i = 0; i < scans; ++i) {
    if (!(poses[i].stamp > 0.0) || (i > 0 && !(poses[i].stamp > stamps.back())))
      throw core::InputError(o.stamps + ": stamp " + std::to_string(i) +
                             " is not positive and increasing");
    stamps.push_back(poses[i].stamp);
  }
  return stamps;
}

int fail(int code, const std::string& message) {
  std::string line = message;
  std::replace(line.begin(), line.end(), '\n', ' ');
  std::cerr << kProgram << ": " << line << std::endl;
  return code;
}

std::size_t convert(const Options& o, rosbag::Bag& bag) {
  std::vector<std::string> files = pcdFiles(o.dir);
  if (o.max_scans > 0 && files.size() > o.max_scans) files.resize(o.max_scans);
  const std::vector<double> stamps = scanStamps(o, files.size());
  std::vector<Eigen::Vector3f> finite;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const io::PcdCloud pcd = io::readPcd(files[i]);
    finite.clear();
    for (const Eigen::Vector3f& p : pcd.points)
      if (p.allFinite()) finite.push_back(p);
    sensor_msgs::PointCloud2 msg;
    conv::toPointCloud2Xyz(finite, msg);
    msg.header.frame_id = o.frame;
    msg.header.stamp = conv::toRosTime(stamps[i]);
    msg.header.seq = static_cast<std::uint32_t>(i);
    bag.write(o.topic, msg.header.stamp, msg);
  }
  return files.size();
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
    std::size_t scans = 0;
    ros_io::writeBagAtomically(o.bag, [&](rosbag::Bag& bag) { scans = convert(o, bag); });
    if (!o.quiet)
      std::printf("%s: %zu clouds on %s (frame %s) -> %s\n", o.dir.c_str(), scans, o.topic.c_str(),
                  o.frame.c_str(), o.bag.c_str());
    return 0;
  } catch (const core::InputError& e) {
    return fail(2, e.what());
  } catch (const std::exception& e) {
    return fail(1, std::string("failed: ") + e.what());
  }
}

}  // namespace
}  // namespace sparse_nav::pcd_to_bag

int main(int argc, char** argv) {
  return sparse_nav::pcd_to_bag::run(std::vector<std::string>(argv + 1, argv + argc));
}
