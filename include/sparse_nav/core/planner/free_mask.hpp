#pragma once
// A read-only picture of where the robot may plan: a dense grid of cells, each "observed free" or
// not. The Voronoi planner samples it along every edge and at the start and goal, because the
// convex hull alone keeps edges that run behind walls or through never-seen rooms.
// Built from the SLAM's FreeSpaceGrid (count > 0) or from a map_server map's free cells
// (io/map_server_map.hpp); unknown cells are never free.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "sparse_nav/core/slam/free_space_grid.hpp"
#include "sparse_nav/core/slam/map_snapshot.hpp"

namespace sparse_nav::core {

struct FreeMask {
  double resolution = 0.1;  ///< cell edge (m)
  double origin_x = 0.0;    ///< map-frame pose of cell (0, 0)'s lower-left corner
  double origin_y = 0.0;
  double origin_yaw = 0.0;  ///< rad; map_server maps may be rotated
  int width = 0, height = 0;
  std::vector<std::uint8_t> free;  ///< row-major, row 0 = lowest y; 1 = free, 0 = not

  /// True when p lies in a free cell; everything outside the window is not free.
  bool isFree(const Eigen::Vector2d& p) const { return isFreeAtCell(cellCoordinates(p)); }
  /// p in continuous cell units of the mask's frame (cell (i, j) covers [i, i+1) x [j, j+1)).
  /// Affine in p, so the samples of a segment can be interpolated between its ends' values.
  Eigen::Vector2d cellCoordinates(const Eigen::Vector2d& p) const {
    double x = p.x() - origin_x, y = p.y() - origin_y;
    if (origin_yaw != 0.0) {
      const double c = std::cos(origin_yaw), s = std::sin(origin_yaw);
      const double lx = c * x + s * y, ly = -s * x + c * y;
      x = lx;
      y = ly;
    }
    return {x / resolution, y / resolution};
  }
  /// isFree for a point given in cell units (cellCoordinates).
  bool isFreeAtCell(const Eigen::Vector2d& cell) const {
    const double fx = std::floor(cell.x()), fy = std::floor(cell.y());
    if (!(fx >= 0.0 && fy >= 0.0 && fx < width && fy < height)) return false;
    return free[static_cast<std::size_t>(fy) * static_cast<std::size_t>(width) +
                static_cast<std::size_t>(fx)] != 0;
  }
  bool empty() const { return free.empty(); }
  /// "" or a message naming the inconsistent field.
  std::string validate() const;
};

/// Cells observed free at least once.
FreeMask freeMaskFromGrid(const FreeSpaceGrid& grid);
/// The snapshot's free grid (free_cells > 0).
FreeMask freeMaskFromSnapshot(const MapSnapshot& snapshot);

}  // namespace sparse_nav::core
