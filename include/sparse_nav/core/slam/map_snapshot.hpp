#pragma once
// The whole state of a 2D sparse map as plain data: what a map file holds. SparsePointMap and
// FreeSpaceGrid convert to and from it; io/map_file.hpp reads and writes it.

#include <cstdint>
#include <vector>

#include "sparse_nav/core/common/pose2.hpp"

namespace sparse_nav::core {

struct MapSnapshot {
  // Parameters the map was built with.
  double eps_d = 0.2;            ///< minimum distance between map points (m)
  double free_resolution = 0.1;  ///< free-space grid cell edge (m)

  struct Keyframe {
    std::uint32_t id = 0;
    double stamp = 0.0;
    Pose2 pose;  ///< keyframe (scan) pose in the map frame
  };
  struct Point {
    double x = 0.0, y = 0.0;                 ///< map frame
    double local_x = 0.0, local_y = 0.0;     ///< in the frame of keyframe `keyframe`
    float normal_x = 0.0f, normal_y = 0.0f;  ///< unit surface normal in the map frame (0,0: none)
    std::uint32_t keyframe = 0;
  };
  std::vector<Keyframe> keyframes;
  std::vector<Point> points;

  // Observed-free-space grid: a dense window of cells; cell (i, j) covers
  // [origin_x + i*res, origin_x + (i+1)*res) x [origin_y + j*res, ...). Row-major, j outer.
  // Value: 0 = never observed, 1..255 = hit count of free observations, saturated.
  double free_origin_x = 0.0, free_origin_y = 0.0;
  std::uint32_t free_width = 0, free_height = 0;
  std::vector<std::uint8_t> free_cells;  ///< size free_width * free_height
};

}  // namespace sparse_nav::core
