#pragma once
// Voxel subsampling of a 3D scan: one point per occupied cube of edge `voxel`. A 3D lidar scan
// has ~10^5 points, dense near the sensor and sparse far away; ICP cost is linear in the points
// and the near ones add little constraint, so the mapper registers and inserts a subsample.
//
// The kept point is the first one of each voxel in input order (a real measurement, not a
// centroid that may float between two surfaces), so the result is deterministic.

#include <Eigen/Core>
#include <vector>

namespace sparse_nav::core {

/// Points of `points` that are finite and within [min_range, max_range] of the origin, one per
/// voxel. voxel <= 0 keeps every such point. Order: first occurrence order.
std::vector<Eigen::Vector3d> voxelSubsample(const std::vector<Eigen::Vector3d>& points,
                                            double voxel, double min_range, double max_range);

/// At most `max_points` of `points`, evenly strided (all of them when there are fewer).
std::vector<Eigen::Vector3d> strideSubsample(const std::vector<Eigen::Vector3d>& points,
                                             std::size_t max_points);

}  // namespace sparse_nav::core
