#pragma once
// The poster's sparse point map in 3D, with what point-to-plane ICP needs from it:
//   - the map itself is SparsePointMap<3>: the exact eps_D rule (a point joins only where no map
//     point lies within eps_D) on the O(1) hash grid of cell edge eps_D, the same code as 2D;
//   - a second SparsePointMap<3> over the same points with a coarse cell (twice the largest
//     query radius), used for the ICP nearest-neighbour and normal queries: a query of radius
//     r <= cell / 2 then touches at most 2 x 2 x 2 cells, where the eps_D grid would touch
//     (2 r / eps_D + 1)^3 (216 at r = 0.5 m, eps_D = 0.2 m);
//   - a surface normal per map point from the principal axes of its map neighbours within
//     normal_radius (Hoppe et al. 1992), recomputed when new points arrive nearby until enough
//     neighbours support it.
// Points are never moved or removed, so both grids keep the same indices.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "sparse_nav/core/slam/sparse_point_map.hpp"

namespace sparse_nav::core {

struct SurfaceMap3Config {
  /// Minimum distance between two map points (m): the poster's eps_D (0.2 m and 2 m).
  double eps_d = 0.2;
  /// Neighbourhood of a point's normal (m); 0 = automatic, max(0.5, 2 eps_d), so that a normal
  /// has neighbours to be estimated from whatever the sampling.
  double normal_radius = 0.0;
  /// Neighbours (the point included) a normal needs; below, the point has no normal and ICP
  /// uses it point-to-point.
  int min_normal_neighbors = 5;
  /// A normal whose neighbourhood is not flat (smallest over middle eigenvalue of the covariance
  /// above this) is dropped: edges and clutter have no single plane.
  double max_planarity_ratio = 0.25;
  /// Empty when valid, else a message naming the bad field.
  std::string validate() const;
  /// normal_radius, or its automatic value.
  double effectiveNormalRadius() const;
};

class SurfaceMap3 {
 public:
  /// max_query_radius: the largest radius nearest() will be asked for (sets the coarse cell).
  /// Throws std::invalid_argument for an invalid config or radius.
  SurfaceMap3(const SurfaceMap3Config& config, double max_query_radius);

  const SurfaceMap3Config& config() const { return config_; }
  const SparsePointMap3& map() const { return map_; }
  std::size_t size() const { return map_.size(); }
  /// Unit normal of map point i, zero when it has none (yet).
  const Eigen::Vector3d& normal(std::uint32_t i) const { return normals_[i]; }

  /// Applies the eps_D rule to every point of `world` in order (each accepted point counts for
  /// the following ones), then updates the normals near the new points. `local` holds the same
  /// points in the scan frame. Returns the number of points added.
  std::size_t insert(const std::vector<Eigen::Vector3d>& world,
                     const std::vector<Eigen::Vector3d>& local, std::uint32_t keyframe);

  /// The ICP target interface (icp.hpp): nearest map point within max_distance of q and its
  /// normal (zero when unknown). Exact nearest neighbour, not an approximation.
  bool nearest(const Eigen::Vector3d& q, double max_distance, Eigen::Vector3d& point,
               Eigen::Vector3d& normal) const;

  /// Bytes held by the points, both grids' index lists and the normals (an estimate).
  std::size_t memoryBytes() const;

 private:
  void updateNormal(std::uint32_t i, std::vector<std::uint32_t>& scratch);

  SurfaceMap3Config config_;
  double normal_radius_;
  SparsePointMap3 map_;    ///< cell eps_D: the eps_D rule
  SparsePointMap3 index_;  ///< coarse cell: ICP and normal queries
  std::vector<Eigen::Vector3d> normals_;
  std::vector<std::uint16_t> support_;  ///< neighbours behind normals_[i]
  std::vector<std::uint32_t> dirty_;
  std::vector<std::uint8_t> is_dirty_;
};

}  // namespace sparse_nav::core
