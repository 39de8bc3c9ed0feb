#pragma once
// map.png: a picture of a SLAM result for people (not for tools; map.pgm is for those).

#include <vector>

#include "sparse_nav/core/common/pose2.hpp"
#include "sparse_nav/core/slam/free_space_grid.hpp"
#include "sparse_nav/core/slam/sparse_point_map.hpp"
#include "sparse_nav/io/image.hpp"

namespace sparse_nav::offline {

/// Observed free space light grey, map points black, the trajectory blue with the start green
/// and the end red, on white; y up. The scale fits everything into `long_side` pixels on the
/// longer side (minus a margin). Never empty: a map with nothing in it gives a blank square.
io::RgbImage renderMapPicture(const core::SparsePointMap2& map, const core::FreeSpaceGrid& free,
                              const std::vector<core::Pose2>& trajectory, int long_side = 1200);

}  // namespace sparse_nav::offline
