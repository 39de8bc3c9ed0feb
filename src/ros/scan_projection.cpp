#include "sparse_nav/ros/scan_projection.hpp"

#include <cmath>

#include "sparse_nav/core/common/scan_points.hpp"

namespace sparse_nav::ros_conversions {

std::string ScanProjectionConfig::validate() const {
  if (!(min_range >= 0.0) || !std::isfinite(min_range)) return "min_range must be finite and >= 0";
  if (!(max_range > min_range)) return "max_range must be > min_range";
  if (std::isnan(angle_min) || std::isnan(angle_max) || !(angle_max > angle_min))
    return "angle_min must be < angle_max";
  return {};
}

double sweepDuration(const sensor_msgs::LaserScan& msg) {
  if (msg.ranges.size() < 2 || !std::isfinite(msg.time_increment)) return 0.0;
  return static_cast<double>(msg.ranges.size() - 1) * msg.time_increment;
}

ProjectedScan projectScan(const sensor_msgs::LaserScan& msg, const tf2::Transform& base_from_laser,
                          const ScanProjectionConfig& config,
                          const std::optional<core::Pose2>& motion) {
  ProjectedScan out;
  out.points.reserve(msg.ranges.size());
  const tf2::Vector3 o = base_from_laser.getOrigin();
  out.viewpoint = Eigen::Vector3d(o.x(), o.y(), o.z());
  core::ScanPointsConfig ranges;
  ranges.min_range = config.min_range;
  ranges.max_range = config.max_range;
  const core::BeamLimits limits = core::beamLimits(ranges, msg.range_min, msg.range_max);
  const std::size_t n = msg.ranges.size();
  const bool deskew = motion && motion->isFinite() && n > 1;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = msg.ranges[i];
    const double a =
        static_cast<double>(msg.angle_min) + static_cast<double>(i) * msg.angle_increment;
    // Non-finite readings are counted before the window (as they always were); the ranges of
    // the rest by the core's classifier. The cloud holds returns only: no-return beams do not
    // cross ROS.
    if (!std::isfinite(a) || !std::isfinite(r)) {
      ++out.stats.nan_or_inf;
      continue;
    }
    if (a < config.angle_min || a > config.angle_max) {
      ++out.out_of_window;
      continue;
    }
    const core::BeamClass c = core::classifyBeam(r, limits);
    core::countBeam(c, out.stats);
    if (c != core::BeamClass::kValid) continue;
    const tf2::Vector3 b = base_from_laser * tf2::Vector3(r * std::cos(a), r * std::sin(a), 0.0);
    Eigen::Vector3d p(b.x(), b.y(), b.z());
    if (deskew) {
      // The base moved by the fraction s of the sweep's motion when this beam was measured.
      const double s = static_cast<double>(i) / static_cast<double>(n - 1);
      const core::Pose2 at(s * motion->x, s * motion->y, s * motion->yaw);
      p.head<2>() = at.transform(p.head<2>());
    }
    out.points.push_back(p);
  }
  return out;
}

}  // namespace sparse_nav::ros_conversions
