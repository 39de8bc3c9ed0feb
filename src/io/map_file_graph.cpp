#include "map_file_graph.hpp"

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace sparse_nav::io {
namespace {

using core::Pose2;
using core::RecordedScan;
using map_file_detail::ByteReader;
using map_file_detail::ByteWriter;
using map_file_detail::checkCountFits;

enum ScanFlags : std::uint8_t {
  kRegistered = 1,
  kHasOdometry = 2,
  kOdometryRestart = 4,
  kLaserScan = 8,
  kKnownFlags = 15,
};

// The smallest encodings, for the count checks: a scan with no points and an empty input.
constexpr std::size_t kScanFixedSize = 8 + 1 + 3 * 8 + 3 * 8 + 9 * 8 + 4;
constexpr std::size_t kMinScanSize = kScanFixedSize + 4;
constexpr std::size_t kLaserFixedSize = 7 * 8 + 4;
constexpr std::size_t kSensorFixedSize = 2 * 8 + 4 + 4;
constexpr std::size_t kLoopSize = 4 + 4 + 3 * 8;
constexpr std::size_t kVectorSize = 2 * 8;

void writePose(ByteWriter& out, const Pose2& p) {
  out.f64(p.x);
  out.f64(p.y);
  out.f64(p.yaw);
}
Pose2 readPose(ByteReader& in, const char* what) {
  Pose2 p;
  p.x = in.f64(what);
  p.y = in.f64(what);
  p.yaw = in.f64(what);
  return p;
}
void writeVectors(ByteWriter& out, const std::vector<Eigen::Vector2d>& v) {
  out.u32(static_cast<std::uint32_t>(v.size()));
  for (const Eigen::Vector2d& p : v) {
    out.f64(p.x());
    out.f64(p.y());
  }
}
std::vector<Eigen::Vector2d> readVectors(ByteReader& in, const char* what) {
  const std::uint32_t n = in.u32(what);
  checkCountFits(in, n, kVectorSize, what);
  std::vector<Eigen::Vector2d> v(n);
  for (Eigen::Vector2d& p : v) {
    p.x() = in.f64(what);
    p.y() = in.f64(what);
  }
  return v;
}

std::size_t scanBytes(const RecordedScan& s) {
  std::size_t n = kScanFixedSize + s.batch.points.size() * 4 * 8;
  if (s.scan) return n + kLaserFixedSize + 4 * s.scan->ranges.size();
  n += 4;
  for (const core::SensorPoints& sp : s.sensors)
    n += kSensorFixedSize + kVectorSize * (sp.points.size() + sp.no_return_ends.size());
  return n;
}

/// Scan s at `pose` (its batch.pose is not read).
void writeScan(ByteWriter& out, const RecordedScan& s, const Pose2& pose) {
  const core::BatchScan& b = s.batch;
  out.f64(s.stamp);
  std::uint8_t flags = 0;
  if (b.registered) flags |= kRegistered;
  if (b.odometry) flags |= kHasOdometry;
  if (b.odometry_restart) flags |= kOdometryRestart;
  if (s.scan) flags |= kLaserScan;
  out.u8(flags);
  writePose(out, pose);
  writePose(out, b.odometry.value_or(Pose2(0.0, 0.0, 0.0)));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.f64(b.information(r, c));
  out.u32(static_cast<std::uint32_t>(b.points.size()));
  for (std::size_t i = 0; i < b.points.size(); ++i) {
    out.f64(b.points[i].x());
    out.f64(b.points[i].y());
    out.f64(b.normals[i].x());
    out.f64(b.normals[i].y());
  }
  if (s.scan) {
    const core::LaserScan& l = *s.scan;
    out.f64(l.angle_min);
    out.f64(l.angle_increment);
    out.f64(l.range_min);
    out.f64(l.range_max);
    writePose(out, l.laser_in_base);
    out.u32(static_cast<std::uint32_t>(l.ranges.size()));
    for (const float r : l.ranges) out.f32(r);
    return;
  }
  out.u32(static_cast<std::uint32_t>(s.sensors.size()));
  for (const core::SensorPoints& sp : s.sensors) {
    out.f64(sp.sensor_origin.x());
    out.f64(sp.sensor_origin.y());
    writeVectors(out, sp.points);
    writeVectors(out, sp.no_return_ends);
  }
}

RecordedScan readScan(ByteReader& in) {
  RecordedScan s;
  core::BatchScan& b = s.batch;
  s.stamp = in.f64("scan stamp");
  const std::uint8_t flags = in.u8("scan flags");
  if (flags & ~kKnownFlags) in.fail("scan flags " + std::to_string(flags) + " has unknown bits");
  b.registered = flags & kRegistered;
  b.odometry_restart = flags & kOdometryRestart;
  b.pose = readPose(in, "scan pose");
  const Pose2 odometry = readPose(in, "scan odometry");
  if (flags & kHasOdometry)
    b.odometry = odometry;
  else if (odometry.x != 0.0 || odometry.y != 0.0 || odometry.yaw != 0.0 ||
           std::signbit(odometry.x) || std::signbit(odometry.y) || std::signbit(odometry.yaw))
    in.fail("a scan without odometry has a non-zero odometry field");  // one encoding per map
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) b.information(r, c) = in.f64("scan information");
  const std::uint32_t n = in.u32("scan point count");
  checkCountFits(in, n, 4 * 8, "scan points");
  b.points.resize(n);
  b.normals.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    b.points[i].x() = in.f64("scan point");
    b.points[i].y() = in.f64("scan point");
    b.normals[i].x() = in.f64("scan normal");
    b.normals[i].y() = in.f64("scan normal");
  }
  if (flags & kLaserScan) {
    core::LaserScan l;
    l.stamp = s.stamp;
    l.angle_min = in.f64("laser scan");
    l.angle_increment = in.f64("laser scan");
    l.range_min = in.f64("laser scan");
    l.range_max = in.f64("laser scan");
    l.laser_in_base = readPose(in, "laser mounting");
    const std::uint32_t beams = in.u32("beam count");
    checkCountFits(in, beams, 4, "ranges");
    l.ranges.resize(beams);
    for (float& r : l.ranges) r = in.f32("range");
    s.scan = std::move(l);
    return s;
  }
  const std::uint32_t lasers = in.u32("laser count");
  checkCountFits(in, lasers, kSensorFixedSize, "lasers");
  s.sensors.resize(lasers);
  for (core::SensorPoints& sp : s.sensors) {
    sp.sensor_origin.x() = in.f64("sensor origin");
    sp.sensor_origin.y() = in.f64("sensor origin");
    sp.points = readVectors(in, "returns");
    sp.no_return_ends = readVectors(in, "no-return ends");
  }
  return s;
}

bool finite(const Pose2& p) { return p.isFinite(); }
bool finite(const std::vector<Eigen::Vector2d>& v) {
  for (const Eigen::Vector2d& p : v)
    if (!p.allFinite()) return false;
  return true;
}

/// Scan s at `pose`.
std::string scanProblem(const RecordedScan& s, const Pose2& pose) {
  const core::BatchScan& b = s.batch;
  if (!std::isfinite(s.stamp) || !finite(pose)) return "a non-finite stamp or pose";
  if (b.odometry && !finite(*b.odometry)) return "a non-finite odometry reading";
  if (!b.information.allFinite()) return "a non-finite registration information";
  if (b.points.size() != b.normals.size()) return "points and normals of different counts";
  if (!finite(b.points) || !finite(b.normals)) return "non-finite points or normals";
  if (s.scan) {
    const core::LaserScan& l = *s.scan;
    if (!s.sensors.empty()) return "both a laser scan and points as input";
    if (l.stamp != s.stamp && !(std::isnan(l.stamp) && std::isnan(s.stamp)))
      return "a laser scan stamped apart from its scan";
    if (!std::isfinite(l.angle_min) || !std::isfinite(l.angle_increment) ||
        !std::isfinite(l.range_min) || !std::isfinite(l.range_max) || !finite(l.laser_in_base))
      return "a laser scan with non-finite geometry";
    return "";
  }
  for (const core::SensorPoints& sp : s.sensors)
    if (!sp.sensor_origin.allFinite() || !finite(sp.points) || !finite(sp.no_return_ends))
      return "non-finite input points";
  return "";
}

/// Recorded scan k's problem (its content at `pose`, its size), or "".
std::string recordedScanProblem(std::size_t k, const RecordedScan& s, const Pose2& pose) {
  if (const std::string p = scanProblem(s, pose); !p.empty())
    return "recorded scan " + std::to_string(k) + " has " + p;
  if (s.batch.points.size() > 0xffffffffu || (s.scan && s.scan->ranges.size() > 0xffffffffu) ||
      s.sensors.size() > 0xffffffffu)
    return "recorded scan " + std::to_string(k) + " is too large";
  return "";
}

std::string robotPoseProblem(const std::optional<Pose2>& pose) {
  return pose && !finite(*pose) ? "the robot pose is not finite" : "";
}
std::string scanCountProblem(std::size_t count) {
  return count > 0x7fffffffu ? "more than 2^31 recorded scans" : "";
}
std::string loopsProblem(const std::vector<core::BatchLoop>& loops, std::size_t scan_count) {
  for (const core::BatchLoop& l : loops) {
    if (l.from < 0 || l.from >= l.to || static_cast<std::size_t>(l.to) >= scan_count)
      return "loop " + std::to_string(l.from) + " -> " + std::to_string(l.to) +
             " is not between two recorded scans (from < to)";
    if (!finite(l.measurement)) return "a loop measurement is not finite";
  }
  return "";
}

[[noreturn]] void refuse(const std::string& problem) {
  throw std::invalid_argument("serializeMap: invalid map: " + problem);
}

}  // namespace

std::size_t graphBytes(const MapFileView& view) {
  std::size_t n = 1 + 3 * 8 + 8 + 8 + kLoopSize * view.loops.size();
  for (std::size_t k = 0; k < view.scan_count; ++k) n += scanBytes(view.scan_of(k));
  return n;
}

void writeGraph(ByteWriter& out, const MapFileView& view) {
  for (const std::string& p : {robotPoseProblem(view.robot_pose), scanCountProblem(view.scan_count),
                               loopsProblem(view.loops, view.scan_count)})
    if (!p.empty()) refuse(p);
  out.u8(view.robot_pose ? 1 : 0);
  writePose(out, view.robot_pose.value_or(Pose2(0.0, 0.0, 0.0)));
  out.u64(view.scan_count);
  for (std::size_t k = 0; k < view.scan_count; ++k) {
    const RecordedScan& s = view.scan_of(k);
    const Pose2 pose = view.pose_of(k);
    if (const std::string p = recordedScanProblem(k, s, pose); !p.empty()) refuse(p);
    writeScan(out, s, pose);
    out.flushIfFull();
  }
  out.u64(view.loops.size());
  for (const core::BatchLoop& l : view.loops) {
    out.u32(static_cast<std::uint32_t>(l.from));
    out.u32(static_cast<std::uint32_t>(l.to));
    writePose(out, l.measurement);
  }
}

void readGraph(ByteReader& in, MapFile& file) {
  const std::uint8_t has_pose = in.u8("robot pose flag");
  if (has_pose > 1) in.fail("robot pose flag " + std::to_string(has_pose) + " is not 0 or 1");
  const Pose2 pose = readPose(in, "robot pose");
  if (has_pose) {
    file.robot_pose = pose;
  } else if (pose.x != 0.0 || pose.y != 0.0 || pose.yaw != 0.0 || std::signbit(pose.x) ||
             std::signbit(pose.y) || std::signbit(pose.yaw)) {
    in.fail("no robot pose, but its field is not zero");
  }
  const std::uint64_t scans = in.u64("recorded scan count");
  checkCountFits(in, scans, kMinScanSize, "recorded scans");
  file.scans.reserve(scans);
  for (std::uint64_t k = 0; k < scans; ++k) file.scans.push_back(readScan(in));
  const std::uint64_t loops = in.u64("loop count");
  checkCountFits(in, loops, kLoopSize, "loops");
  file.loops.resize(loops);
  for (core::BatchLoop& l : file.loops) {
    const std::uint32_t from = in.u32("loop");
    const std::uint32_t to = in.u32("loop");
    if (from >= to || to >= scans)
      in.fail("loop " + std::to_string(from) + " -> " + std::to_string(to) + " is not between " +
              "two of the " + std::to_string(scans) + " recorded scans (from < to)");
    l.from = static_cast<int>(from);
    l.to = static_cast<int>(to);
    l.measurement = readPose(in, "loop measurement");
  }
}

std::string graphProblem(const MapFile& file) {
  if (std::string p = robotPoseProblem(file.robot_pose); !p.empty()) return p;
  if (std::string p = scanCountProblem(file.scans.size()); !p.empty()) return p;
  for (std::size_t k = 0; k < file.scans.size(); ++k)
    if (std::string p = recordedScanProblem(k, file.scans[k], file.scans[k].batch.pose); !p.empty())
      return p;
  return loopsProblem(file.loops, file.scans.size());
}

}  // namespace sparse_nav::io
