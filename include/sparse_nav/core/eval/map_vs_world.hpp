#pragma once
// How well a map's points match the world they were made in (simmap's ground truth).

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "sparse_nav/core/sim/occupancy_world.hpp"

namespace sparse_nav::core {

struct MapVsWorld {
  double rmse_m = 0.0;      ///< distance to the nearest true obstacle cell, over the others
  std::size_t phantom = 0;  ///< points farther than `phantom_distance` from every obstacle
  std::size_t points = 0;
};

/// Each point's distance to the centre of the nearest obstacle cell of `world` (outside the grid
/// is an obstacle, as in the simulator); a point farther
/// than `phantom_distance` stands where no wall is (a person who walked by, a door since opened).
MapVsWorld compareMapToWorld(const std::vector<Eigen::Vector2d>& points,
                             const sim::OccupancyWorld& world, double phantom_distance = 0.3);

}  // namespace sparse_nav::core
