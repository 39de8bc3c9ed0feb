#pragma once
// Converts a range scan into Cartesian points in the robot base frame, dropping and counting
// invalid readings, and estimates a surface normal per point from its scan neighbours.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sparse_nav/core/common/laser_scan.hpp"

namespace sparse_nav::core {

struct ScanPointsConfig {
  /// Readings closer than this are dropped (robot body, dust), on top of the scan's range_min.
  double min_range = 0.05;
  /// Readings farther than this are dropped: far returns are sparse and angularly noisy (m).
  double max_range = 40.0;
  std::string validate() const;
};

struct ScanPoints {
  std::vector<Eigen::Vector2d> points;   ///< valid returns, base frame, in beam order
  std::vector<Eigen::Vector2d> normals;  ///< unit normals facing the sensor; zero when unknown
  /// End points of beams that gave no return (max range), cut at max_range: free space only.
  std::vector<Eigen::Vector2d> no_return_ends;
  Eigen::Vector2d sensor_origin = Eigen::Vector2d::Zero();  ///< laser position, base frame
  ScanFilterStats stats;
};

/// What one laser reading is, in the order checked (REP-117): NaN or -inf (invalid), +inf (no
/// return), below the minimum range, at or beyond the scan's range_max (no return), beyond the
/// configured max_range (dropped: sparse and noisy), or a valid return. The one classifier of
/// both scanToPoints and the LaserBridge's ros_conversions::projectScan.
enum class BeamClass { kInvalid, kNoReturnInfinite, kBelowMin, kNoReturn, kBeyondMax, kValid };

struct BeamLimits {
  double lo = 0.0;         ///< max(config.min_range, scan range_min) (m)
  double hi = 0.0;         ///< min(config.max_range, range_max) (m)
  double range_max = 0.0;  ///< the scan's range_max, else config.max_range when it has none
};
BeamLimits beamLimits(const ScanPointsConfig& config, double scan_range_min, double scan_range_max);
BeamClass classifyBeam(double range, const BeamLimits& limits);
/// Counts a classified reading in its ScanFilterStats field.
void countBeam(BeamClass c, ScanFilterStats& stats);

/// Converts `scan` with its laser mounting into base-frame points (invalid readings counted).
ScanPoints scanToPoints(const LaserScan& scan, const ScanPointsConfig& config);

/// Fills `normals` for `points` (ordered along the scan): PCA over the neighbours within
/// `radius` (widened to three beam spacings, at most 4 x radius, where returns are sparse) among
/// the `window` previous and next points. Zero when fewer than 3 neighbours or
/// the neighbourhood is not line-like.
void estimateScanNormals(const std::vector<Eigen::Vector2d>& points,
                         const Eigen::Vector2d& sensor_origin, double radius, int window,
                         std::vector<Eigen::Vector2d>& normals);

/// Keeps at most one point per cell of edge `cell` (the first one seen): a cheap, order-keeping
/// voxel filter. Returns the indices kept.
std::vector<int> voxelSubsample(const std::vector<Eigen::Vector2d>& points, double cell);

/// The points at `indices`, in that order (e.g. the result of voxelSubsample).
std::vector<Eigen::Vector2d> pick(const std::vector<Eigen::Vector2d>& points,
                                  const std::vector<int>& indices);

}  // namespace sparse_nav::core
