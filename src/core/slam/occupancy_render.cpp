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

/// Bounding box of the observed free cells in output cells (the free grid's window is padded
/// with never-observed cells when it grows; those would only add unknown margin).
void addObservedFree(const FreeSpaceGrid& free, double resolution, CellBox& box) {
  const auto& grid = free.grid();
  int lx0 = INT_MAX, ly0 = INT_MAX, lx1 = INT_MIN, ly1 = INT_MIN;
  for (int y = 0; y < grid.height(); ++y) {
    const std::uint8_t* row = grid.data() + grid.index(0, y);
    for (int x = 0; x < grid.width(); ++x) {
      if (row[x] == 0) continue;
      lx0 = std::min(lx0, x);
      lx1 = std::max(lx1, x);
      ly0 = std::min(ly0, y);
      ly1 = std::max(ly1, y);
    }
  }
  if (lx0 > lx1) return;
  const double r = grid.resolution();
  // Lower corners are inclusive, upper corners exclusive; a cell of rounding slack either way
  // only widens the unknown border.
  box.add(cellOf((grid.minX() + lx0) * r, resolution), cellOf((grid.minY() + ly0) * r, resolution));
  box.add(static_cast<long long>(std::ceil((grid.minX() + lx1 + 1) * r / resolution)) - 1,
          static_cast<long long>(std::ceil((grid.minY() + ly1 + 1) * r / resolution)) - 1);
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
