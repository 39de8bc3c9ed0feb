#pragma once
// Converts a range scan into Cartesian points in the robot base frame, dropping and counting
// invalid readings, and estimates a surface normal per point from its scan neighbours.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sparse_nav/core/laser_scan.hpp"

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
