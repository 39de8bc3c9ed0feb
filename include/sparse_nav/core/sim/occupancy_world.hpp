#pragma once
// The simulator's world: a plain occupancy grid (the io layer converts map_server maps, see
// sparse_nav/io/sim_world.hpp), with the two geometric queries the simulator needs: a laser ray
// cast and a disc (robot footprint) collision test.

#include <cstdint>
#include <string>
#include <vector>

namespace sparse_nav::core::sim {

struct OccupancyWorld {
  int width = 0;
  int height = 0;
  double resolution = 0.05;  ///< m per cell
  double origin_x = 0.0;     ///< map-frame position of cell (0, 0)'s lower-left corner
  double origin_y = 0.0;
  /// Row-major, row 0 = lowest y (nav_msgs/OccupancyGrid order): 1 obstacle, 0 free.
  std::vector<std::uint8_t> occupied;

  std::string validate() const;  ///< "" or what is inconsistent

  /// Cells outside the grid are obstacles, for collisions and for the laser alike: the world's
  /// border is a wall (an invisible one would stop the robot where its laser sees free space).
  bool cellOccupied(int cx, int cy) const;
  bool occupiedAt(double x, double y) const;

  /// Distance from (x, y) along `angle` to the first obstacle cell's boundary (the grid's border
  /// included), or +inf when there is none within `max_range`. Exact grid traversal (Amanatides &
  /// Woo, "A Fast Voxel Traversal Algorithm for Ray Tracing", Eurographics 1987): every cell the
  /// ray touches is visited, so a one-cell wall is never skipped. A ray starting inside an obstacle
  /// returns 0.
  double castRay(double x, double y, double angle, double max_range) const;

  /// True when a disc of `radius` centred at (x, y) overlaps an obstacle cell (or leaves the
  /// grid).
  bool discCollides(double x, double y, double radius) const;

  /// Marks the cells whose centre lies within `radius` of (x, y) as obstacles, and the cell
  /// holding (x, y) itself (a dynamic obstacle for tests: a box on the floor). Cells outside the
  /// grid are left alone (they are obstacles already).
  void addDisc(double x, double y, double radius);
  /// Marks the cells that the segment (x1, y1)-(x2, y2) passes through, one cell thick at least
  /// (a closed door: a wall of cells that no ray or disc crosses).
  void addSegment(double x1, double y1, double x2, double y2);
};

}  // namespace sparse_nav::core::sim
