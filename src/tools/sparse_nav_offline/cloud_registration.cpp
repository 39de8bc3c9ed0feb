#include "cloud_registration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sparse_nav::offline {

namespace {

// The Slam nodelet of the first ROS slice (src/nodelets/slam.cpp) turns each base-frame point
// into a beam of a synthetic scan centred on the base origin; this is the same function, kept
// until the nodelet calls a core points entry point (Mapper::processPoints), which this file
// then calls too.
constexpr double kBinIncrement = 2.0 * M_PI / 32768.0;

core::LaserScan pointsToScan(const std::vector<Eigen::Vector2d>& points, double stamp) {
  core::LaserScan scan;
  scan.stamp = stamp;
  scan.range_min = 0.0;
  scan.range_max = std::numeric_limits<double>::infinity();
  scan.angle_increment = kBinIncrement;
  if (points.empty()) return scan;
  std::vector<double> angles(points.size());
  double lo = M_PI, hi = -M_PI;
  for (std::size_t i = 0; i < points.size(); ++i) {
    angles[i] = std::atan2(points[i].y(), points[i].x());
    lo = std::min(lo, angles[i]);
    hi = std::max(hi, angles[i]);
  }
  scan.angle_min = lo;
  const auto bins = static_cast<std::size_t>(std::lround((hi - lo) / kBinIncrement)) + 1;
  scan.ranges.assign(bins, std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto b = static_cast<std::size_t>(std::lround((angles[i] - lo) / kBinIncrement));
    const float r = static_cast<float>(points[i].norm());
    float& slot = scan.ranges[std::min(b, bins - 1)];
    if (!(slot <= r)) slot = r;
  }
  return scan;
}

}  // namespace

core::ScanUpdate registerCloud(core::Mapper& mapper, const std::vector<Eigen::Vector2d>& points,
                               double stamp, const std::optional<core::Pose2>& odometry) {
  return mapper.processScan(pointsToScan(points, stamp), odometry);
}

}  // namespace sparse_nav::offline
