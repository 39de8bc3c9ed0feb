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

OccupancyRowRenderer::OccupancyRowRenderer(const SparsePointMap2& map, const FreeSpaceGrid& free,
                                           double resolution)
    : free_(free), resolution_(resolution) {
  if (!(resolution > 0.0) || !(resolution <= 10.0))
    throw std::invalid_argument("occupancy resolution must be in (0, 10] m, got " +
                                std::to_string(resolution));
  CellBox box;
  addObservedFree(free, resolution, box);
  for (const auto& p : map.points()) {
    if (!p.position.allFinite()) continue;
    box.add(cellOf(p.position.x(), resolution), cellOf(p.position.y(), resolution));
  }
  if (box.empty()) return;
  box.x0 -= 1;
  box.y0 -= 1;
  box.x1 += 1;
  box.y1 += 1;
  const long long w = box.x1 - box.x0 + 1, h = box.y1 - box.y0 + 1;
  if (w > kMaxCells / h)
    throw std::invalid_argument("occupancy grid of " + std::to_string(w) + " x " +
                                std::to_string(h) + " cells is too large");
  width_ = static_cast<int>(w);
  height_ = static_cast<int>(h);
  x0_ = box.x0;
  y0_ = box.y0;
  // The occupied cells by row (a counting sort): each row's cells are then a short list.
  row_start_.assign(static_cast<std::size_t>(height_) + 1, 0);
  for (const auto& p : map.points())
    if (p.position.allFinite()) ++row_start_[cellOf(p.position.y(), resolution) - y0_ + 1];
  for (std::size_t y = 1; y < row_start_.size(); ++y) row_start_[y] += row_start_[y - 1];
  occupied_x_.resize(row_start_.back());
  std::vector<std::uint32_t> next(row_start_.begin(), row_start_.end() - 1);
  for (const auto& p : map.points()) {
    if (!p.position.allFinite()) continue;
    const long long y = cellOf(p.position.y(), resolution) - y0_;
    occupied_x_[next[y]++] = static_cast<std::uint32_t>(cellOf(p.position.x(), resolution) - x0_);
  }
}

void OccupancyRowRenderer::renderRow(int y, std::int8_t* out) const {
  std::fill(out, out + width_, kOccupancyUnknown);
  if (!free_.grid().empty()) {
    const double cy = (static_cast<double>(y0_ + y) + 0.5) * resolution_;
    for (int x = 0; x < width_; ++x) {
      const double cx = (static_cast<double>(x0_ + x) + 0.5) * resolution_;
      if (free_.freeCount(Eigen::Vector2d(cx, cy)) > 0) out[x] = kOccupancyFree;
    }
  }
  // After the free pass: a cell holding a map point is occupied even if rays also crossed it.
  for (std::uint32_t k = row_start_[y]; k < row_start_[y + 1]; ++k)
    out[occupied_x_[k]] = kOccupancyOccupied;
}

OccupancyGridData renderOccupancy(const SparsePointMap2& map, const FreeSpaceGrid& free,
                                  double resolution) {
  const OccupancyRowRenderer rows(map, free, resolution);
  OccupancyGridData out;
  out.resolution = resolution;
  if (rows.width() == 0) return out;
  out.width = rows.width();
  out.height = rows.height();
  out.origin_x = rows.originX();
  out.origin_y = rows.originY();
  out.cells.resize(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height));
  for (int y = 0; y < out.height; ++y)
    rows.renderRow(y, out.cells.data() + static_cast<std::size_t>(y) * out.width);
  return out;
}

}  // namespace sparse_nav::core
