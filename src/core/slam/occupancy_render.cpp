#include "sparse_nav/core/slam/occupancy_render.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sparse_nav::core {
namespace {

constexpr long long kMaxCells = 400'000'000;

/// An inclusive range of global cell indices in x and y; empty until the first add.
struct CellBox {
  long long x0 = LLONG_MAX, y0 = LLONG_MAX, x1 = LLONG_MIN, y1 = LLONG_MIN;
  bool empty() const { return x0 > x1; }
  void add(long long x, long long y) {
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x);
    y1 = std::max(y1, y);
  }
};

long long cellOf(double v, double resolution) {
  return static_cast<long long>(std::floor(v / resolution));
}

/// Bounding box of the observed free cells in output cells (tiles hold unobserved cells too;
/// those would only add unknown margin).
void addObservedFree(const FreeSpaceGrid& free, double resolution, CellBox& box) {
  const auto& grid = free.grid();
  using Grid = TiledGrid<std::uint8_t>;
  CellBox cells;  // in free-grid cells
  grid.forEachTile([&](int tx, int ty, const std::uint8_t* tile) {
    for (int y = 0; y < Grid::kTileSize; ++y)
      for (int x = 0; x < Grid::kTileSize; ++x)
        if (tile[static_cast<std::size_t>(y) * Grid::kTileSize + x] != 0)
          cells.add(static_cast<long long>(tx) * Grid::kTileSize + x,
                    static_cast<long long>(ty) * Grid::kTileSize + y);
  });
  if (cells.empty()) return;
  const double r = grid.resolution();
  // Lower corners are inclusive, upper corners exclusive; a cell of rounding slack either way
  // only widens the unknown border.
  box.add(cellOf(static_cast<double>(cells.x0) * r, resolution),
          cellOf(static_cast<double>(cells.y0) * r, resolution));
  box.add(
      static_cast<long long>(std::ceil(static_cast<double>(cells.x1 + 1) * r / resolution)) - 1,
      static_cast<long long>(std::ceil(static_cast<double>(cells.y1 + 1) * r / resolution)) - 1);
}

}  // namespace

OccupancyGridData renderOccupancy(const SparsePointMap2& map, const FreeSpaceGrid& free,
                                  double resolution) {
  if (!(resolution > 0.0) || !(resolution <= 10.0))
    throw std::invalid_argument("occupancy resolution must be in (0, 10] m, got " +
                                std::to_string(resolution));
  CellBox box;
  addObservedFree(free, resolution, box);
  for (const auto& p : map.points()) {
    if (!p.position.allFinite()) continue;
    box.add(cellOf(p.position.x(), resolution), cellOf(p.position.y(), resolution));
  }

  OccupancyGridData out;
  out.resolution = resolution;
  if (box.empty()) return out;
  box.x0 -= 1;
  box.y0 -= 1;
  box.x1 += 1;
  box.y1 += 1;
  const long long w = box.x1 - box.x0 + 1, h = box.y1 - box.y0 + 1;
  if (w > kMaxCells / h)
    throw std::invalid_argument("occupancy grid of " + std::to_string(w) + " x " +
                                std::to_string(h) + " cells is too large");
  out.width = static_cast<int>(w);
  out.height = static_cast<int>(h);
  out.origin_x = static_cast<double>(box.x0) * resolution;
  out.origin_y = static_cast<double>(box.y0) * resolution;
  out.cells.assign(static_cast<std::size_t>(w * h), kOccupancyUnknown);

  if (!free.grid().empty()) {
    for (int y = 0; y < out.height; ++y) {
      const double cy = (static_cast<double>(box.y0 + y) + 0.5) * resolution;
      std::int8_t* row = out.cells.data() + static_cast<std::size_t>(y) * out.width;
      for (int x = 0; x < out.width; ++x) {
        const double cx = (static_cast<double>(box.x0 + x) + 0.5) * resolution;
        if (free.freeCount(Eigen::Vector2d(cx, cy)) > 0) row[x] = kOccupancyFree;
      }
    }
  }
  // After the free pass: a cell holding a map point is occupied even if rays also crossed it.
  for (const auto& p : map.points()) {
    if (!p.position.allFinite()) continue;
    const long long x = cellOf(p.position.x(), resolution) - box.x0;
    const long long y = cellOf(p.position.y(), resolution) - box.y0;
    out.cells[static_cast<std::size_t>(y * w + x)] = kOccupancyOccupied;
  }
  return out;
}

}  // namespace sparse_nav::core
