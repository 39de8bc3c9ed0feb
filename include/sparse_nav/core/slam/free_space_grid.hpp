#pragma once
// The coarse observed-free-space grid beside the sparse point map: every registered scan is
// ray-cast into it, so the planner can refuse never-seen space and the map can be rendered as an
// occupancy grid (occupied = map points, free = observed free, unknown = everything else).
// Tiled: a tile exists only where a ray crossed it. The grid's bounding-box view (the window a
// dense grid would have had) is what the map file and the planner's free mask hold.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "sparse_nav/core/common/tiled_grid.hpp"
#include "sparse_nav/core/slam/map_snapshot.hpp"

namespace sparse_nav::core {

struct FreeSpaceGridConfig {
  double resolution = 0.1;       ///< cell edge (m)
  double max_ray_length = 12.0;  ///< rays are cut at this length (m): far cells are unreliable
  std::string validate() const;
};

class FreeSpaceGrid {
 public:
  using Config = FreeSpaceGridConfig;

  explicit FreeSpaceGrid(const Config& config = Config());

  const Config& config() const { return config_; }
  /// Marks the cells from `origin` up to (not including) the cell of each end point as free.
  void addScan(const Eigen::Vector2d& origin, const std::vector<Eigen::Vector2d>& ends);
  /// Takes back what addScan(origin, ends) added: each cell on the rays counts one observation
  /// less. Exact below the 255 cap; a capped cell stays capped (its true count is unknown), so
  /// it never turns unobserved while other scans may still see it. The grid's window does not
  /// shrink.
  void removeScan(const Eigen::Vector2d& origin, const std::vector<Eigen::Vector2d>& ends);

  /// Number of free observations of the cell containing p (0 = never observed free).
  std::uint8_t freeCount(const Eigen::Vector2d& p) const;
  bool isObservedFree(const Eigen::Vector2d& p) const { return freeCount(p) > 0; }

  const TiledGrid<std::uint8_t>& grid() const { return grid_; }
  void clear() { grid_.clear(); }

  /// Copies the grid into / out of a snapshot.
  void toSnapshot(MapSnapshot& s) const;
  /// Throws std::invalid_argument when the snapshot's grid is inconsistent.
  void fromSnapshot(const MapSnapshot& s);

 private:
  /// addScan (step +1) and removeScan (step -1).
  void castScan(const Eigen::Vector2d& origin, const std::vector<Eigen::Vector2d>& ends, int step);
  void rayCast(TileWriter<std::uint8_t>& writer, int x0, int y0, int x1, int y1, int step);

  Config config_;
  double inv_res_;
  TiledGrid<std::uint8_t> grid_;
};

}  // namespace sparse_nav::core
