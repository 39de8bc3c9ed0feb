#pragma once
// plan.png: a picture of a planning result for people.

#include <Eigen/Core>
#include <vector>

#include "sparse_nav/core/planner/free_mask.hpp"
#include "sparse_nav/core/planner/voronoi_planner.hpp"
#include "sparse_nav/io/image.hpp"

namespace sparse_nav::offline {

/// On white, y up: observed free space light grey, Voronoi edges pruned for clearance or free
/// space light red, those outside or crossing the hull faint beige, kept edges green, the convex
/// hull orange, map points black, the path blue (the graph path before shortcutting thin and light
/// blue), start green and goal red. The scale fits the observed map and the points into `long_side`
/// pixels on the longer side.
io::RgbImage renderPlanPicture(const core::VoronoiPlanner& planner, const core::FreeMask& free,
                               const core::PlanResult& result, const Eigen::Vector2d& start,
                               const Eigen::Vector2d& goal, int long_side = 1200);

}  // namespace sparse_nav::offline
