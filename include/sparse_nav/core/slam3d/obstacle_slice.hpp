#pragma once
// The 2D obstacle slice of a 3D sparse point map, for the 2D planner: the map points whose
// height (z in the map frame) lies in [min_height, max_height] are projected to the floor
// (z = 0) and thinned by the poster's eps_D rule in 2D (a projected point is kept only where no
// kept point lies within eps_d), so the planner's Voronoi sites stay as sparse as a 2D map's.
// The floor (below min_height) and what the robot passes under (above max_height) are left out.
//
// The slice grows with the map: update() looks only at map points added since the last call
// (map points are never moved or removed), so its cost follows the new points, not the map.

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "sparse_nav/core/slam/sparse_point_map.hpp"

namespace sparse_nav::core {

struct ObstacleSliceConfig {
  /// Height band (m, map frame z) of what blocks the robot: above the floor, below the top of
  /// the robot (a table top above max_height is passed under, its legs are in the slice).
  double min_height = 0.1;
  double max_height = 1.5;
  /// Spacing of the slice's points in 2D (m): the 2D eps_D rule.
  double eps_d = 0.2;
  /// Empty when valid, else a message naming the bad field.
  std::string validate() const;
};

class ObstacleSlice {
 public:
  /// Throws std::invalid_argument for an invalid config.
  explicit ObstacleSlice(const ObstacleSliceConfig& config = ObstacleSliceConfig());

  const ObstacleSliceConfig& config() const { return config_; }
  /// Takes the points of `map` added since the last update (or all, after reset()). Returns the
  /// number of slice points added.
  std::size_t update(const SparsePointMap3& map);
  /// Forget the slice (the 3D map was reset).
  void reset();

  /// The slice: 2D points in the map frame, in the order they joined.
  std::vector<Eigen::Vector2d> points() const;
  std::size_t size() const { return slice_.size(); }

 private:
  ObstacleSliceConfig config_;
  SparsePointMap2 slice_;
  std::size_t seen_ = 0;  ///< map points already looked at
};

}  // namespace sparse_nav::core
