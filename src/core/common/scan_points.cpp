#include "sparse_nav/core/common/scan_points.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdint>
#include <unordered_set>

namespace sparse_nav::core {

std::string ScanPointsConfig::validate() const {
  if (!(min_range >= 0.0) || !std::isfinite(min_range))
    return "min_range must be >= 0 m, got " + std::to_string(min_range);
  if (!(max_range > min_range) || !std::isfinite(max_range))
    return "max_range must be > min_range, got " + std::to_string(max_range);
  return {};
}

BeamLimits beamLimits(const ScanPointsConfig& config, double scan_range_min,
                      double scan_range_max) {
  BeamLimits l;
  l.lo = std::max(config.min_range, scan_range_min);
  l.range_max = scan_range_max > 0.0 ? scan_range_max : config.max_range;
  l.hi = std::min(config.max_range, l.range_max);
  return l;
}

BeamClass classifyBeam(double range, const BeamLimits& limits) {
  // +inf is how ROS drivers report "no return" (REP-117); NaN is an invalid measurement.
  if (!std::isfinite(range))
    return range > 0.0 ? BeamClass::kNoReturnInfinite : BeamClass::kInvalid;
  if (range < limits.lo) return BeamClass::kBelowMin;
  if (range >= limits.range_max) return BeamClass::kNoReturn;
  if (range > limits.hi) return BeamClass::kBeyondMax;
  return BeamClass::kValid;
}

void countBeam(BeamClass c, ScanFilterStats& stats) {
  switch (c) {
    case BeamClass::kInvalid:
    case BeamClass::kNoReturnInfinite:
      ++stats.nan_or_inf;
      break;
    case BeamClass::kBelowMin:
      ++stats.below_min;
      break;
    case BeamClass::kNoReturn:
    case BeamClass::kBeyondMax:
      ++stats.max_range;
      break;
    case BeamClass::kValid:
      ++stats.valid;
      break;
  }
}

ScanPoints scanToPoints(const LaserScan& scan, const ScanPointsConfig& config) {
  ScanPoints out;
  out.points.reserve(scan.ranges.size());
  out.sensor_origin = scan.laser_in_base.translation();
  const BeamLimits limits = beamLimits(config, scan.range_min, scan.range_max);
  const double hi = limits.hi;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    if (!std::isfinite(a)) {
      // A NaN angle_min/angle_increment makes every beam unusable, whatever its range.
      ++out.stats.nan_or_inf;
      continue;
    }
    const BeamClass c = classifyBeam(r, limits);
    countBeam(c, out.stats);
    if (c == BeamClass::kNoReturnInfinite || c == BeamClass::kNoReturn)
      out.no_return_ends.push_back(
          scan.laser_in_base.transform({hi * std::cos(a), hi * std::sin(a)}));
    if (c == BeamClass::kValid)
      out.points.push_back(scan.laser_in_base.transform({r * std::cos(a), r * std::sin(a)}));
  }
  return out;
}

void estimateScanNormals(const std::vector<Eigen::Vector2d>& points,
                         const Eigen::Vector2d& sensor_origin, double radius, int window,
                         std::vector<Eigen::Vector2d>& normals) {
  const int n = static_cast<int>(points.size());
  normals.assign(points.size(), Eigen::Vector2d::Zero());
  for (int i = 0; i < n; ++i) {
    // Far returns are sparse (1 deg beams are 0.5 m apart at 30 m): widen the neighbourhood to a
    // few beam spacings there, or far walls would get no normal at all.
    double spacing = 1e9;
    if (i > 0) spacing = std::min(spacing, (points[i] - points[i - 1]).norm());
    if (i + 1 < n) spacing = std::min(spacing, (points[i] - points[i + 1]).norm());
    const double r = std::max(radius, std::min(3.0 * spacing, 4.0 * radius));
    const double r2 = r * r;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    Eigen::Matrix2d outer = Eigen::Matrix2d::Zero();
    int count = 0;
    for (int j = std::max(0, i - window); j <= std::min(n - 1, i + window); ++j) {
      if ((points[j] - points[i]).squaredNorm() > r2) continue;
      sum += points[j];
      outer += points[j] * points[j].transpose();
      ++count;
    }
    if (count < 3) continue;
    const Eigen::Vector2d mean = sum / count;
    const Eigen::Matrix2d cov = outer / count - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    const double l0 = es.eigenvalues()[0], l1 = es.eigenvalues()[1];
    // Line-like only: the spread across the line must be small against the spread along it.
    if (!(l1 > 1e-8) || l0 > 0.1 * l1) continue;
    Eigen::Vector2d nrm = es.eigenvectors().col(0);
    if (nrm.dot(sensor_origin - points[i]) < 0.0) nrm = -nrm;
    normals[i] = nrm.normalized();
  }
}

std::vector<int> voxelSubsample(const std::vector<Eigen::Vector2d>& points, double cell) {
  std::vector<int> kept;
  kept.reserve(points.size());
  std::unordered_set<std::uint64_t> seen;
  seen.reserve(points.size() * 2);
  const double inv = 1.0 / cell;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto cx = static_cast<std::int64_t>(std::floor(points[i].x() * inv));
    const auto cy = static_cast<std::int64_t>(std::floor(points[i].y() * inv));
    const std::uint64_t key =
        (static_cast<std::uint64_t>(cx) << 32) ^ (static_cast<std::uint64_t>(cy) & 0xffffffffULL);
    if (seen.insert(key).second) kept.push_back(static_cast<int>(i));
  }
  return kept;
}

std::vector<Eigen::Vector2d> pick(const std::vector<Eigen::Vector2d>& points,
                                  const std::vector<int>& indices) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(indices.size());
  for (const int i : indices) out.push_back(points[static_cast<std::size_t>(i)]);
  return out;
}

}  // namespace sparse_nav::core
