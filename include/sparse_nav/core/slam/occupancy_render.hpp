#pragma once
// Renders the sparse map and its observed-free-space grid as a dense occupancy grid, for
// map_server files and nav_msgs/OccupancyGrid. The sparse map itself stays the source of truth;
// this is a derived view, so it is computed on demand and never stored.

#include <cstdint>
#include <vector>

#include "sparse_nav/core/slam/free_space_grid.hpp"
#include "sparse_nav/core/slam/sparse_point_map.hpp"

namespace sparse_nav::core {

inline constexpr std::int8_t kOccupancyUnknown = -1;
inline constexpr std::int8_t kOccupancyFree = 0;
inline constexpr std::int8_t kOccupancyOccupied = 100;

/// A dense occupancy grid in the nav_msgs/OccupancyGrid convention.
struct OccupancyGridData {
  int width = 0;
  int height = 0;
  double resolution = 0.0;                ///< m per cell
  double origin_x = 0.0, origin_y = 0.0;  ///< lower-left corner of cell (0, 0), map frame
  /// Row-major, row 0 = lowest y: -1 unknown, 0 free, 100 occupied.
  std::vector<std::int8_t> cells;

  std::int8_t at(int x, int y) const {
    return cells[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + x];
  }
};

/// Cells whose centre lies in observed free space (free count > 0) are free, cells that contain
/// a map point are occupied (occupied wins over free), all others unknown. The grid covers the
/// bounding box of the observed free cells and of the map points, plus a one-cell border of
/// unknown, with its origin on a multiple of `resolution` (so renders of a growing map line up).
/// The free grid's unobserved padding is not included. An empty map and free grid give a 0 x 0
/// grid. Throws std::invalid_argument unless 0 < resolution <= 10 m, or if the grid would
/// exceed 400M cells (a sign of a wrong resolution or a runaway pose).
OccupancyGridData renderOccupancy(const SparsePointMap2& map, const FreeSpaceGrid& free,
                                  double resolution);

/// renderOccupancy's grid one row at a time, without the dense grid (a large map's at 0.05 m is
/// tens of MB): renderRow(y) gives exactly row y of renderOccupancy's cells. Keeps references
/// to `free` (which must outlive it) and a list of the occupied cells (4 bytes per map point).
class OccupancyRowRenderer {
 public:
  /// Throws as renderOccupancy does.
  OccupancyRowRenderer(const SparsePointMap2& map, const FreeSpaceGrid& free, double resolution);
  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  double originX() const { return static_cast<double>(x0_) * resolution_; }
  double originY() const { return static_cast<double>(y0_) * resolution_; }
  /// Row y (0 = lowest y, y < height()) into out[0 .. width()).
  void renderRow(int y, std::int8_t* out) const;

 private:
  const FreeSpaceGrid& free_;
  double resolution_;
  long long x0_ = 0, y0_ = 0;  ///< global cell of (0, 0)
  int width_ = 0, height_ = 0;
  std::vector<std::uint32_t> row_start_;  ///< occupied_x_ of row y: [row_start_[y], [y + 1])
  std::vector<std::uint32_t> occupied_x_;
};

}  // namespace sparse_nav::core
