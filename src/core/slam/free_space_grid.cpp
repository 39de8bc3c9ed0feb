#include "sparse_nav/core/slam/free_space_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "sparse_nav/core/common/grid_line.hpp"

namespace sparse_nav::core {

std::string FreeSpaceGridConfig::validate() const {
  if (!(resolution > 0.0) || resolution > 5.0)
    return "free-space resolution must be in (0, 5] m, got " + std::to_string(resolution);
  if (!(max_ray_length > 0.0) || !std::isfinite(max_ray_length))
    return "max_ray_length must be > 0 m, got " + std::to_string(max_ray_length);
  return {};
}

FreeSpaceGrid::FreeSpaceGrid(const Config& config)
    : config_(config), inv_res_(1.0 / config.resolution), grid_(config.resolution, 0, 64) {}

std::uint8_t FreeSpaceGrid::freeCount(const Eigen::Vector2d& p) const {
  return grid_.atGlobal(TiledGrid<std::uint8_t>::globalCell(p.x(), inv_res_),
                        TiledGrid<std::uint8_t>::globalCell(p.y(), inv_res_));
}

void FreeSpaceGrid::addScan(const Eigen::Vector2d& origin,
                            const std::vector<Eigen::Vector2d>& ends) {
  castScan(origin, ends, 1);
}

void FreeSpaceGrid::removeScan(const Eigen::Vector2d& origin,
                               const std::vector<Eigen::Vector2d>& ends) {
  castScan(origin, ends, -1);
}

void FreeSpaceGrid::castScan(const Eigen::Vector2d& origin,
                             const std::vector<Eigen::Vector2d>& ends, int step) {
  if (ends.empty()) return;
  const int ox = TiledGrid<std::uint8_t>::globalCell(origin.x(), inv_res_);
  const int oy = TiledGrid<std::uint8_t>::globalCell(origin.y(), inv_res_);
  // Grow once for the whole scan, not per ray.
  int x0 = ox, y0 = oy, x1 = ox, y1 = oy;
  std::vector<Eigen::Vector2i> cells;
  cells.reserve(ends.size());
  const double max_len = config_.max_ray_length;
  for (const auto& e : ends) {
    Eigen::Vector2d d = e - origin;
    const double len = d.norm();
    if (!std::isfinite(len)) continue;
    if (len > max_len) d *= max_len / len;
    const Eigen::Vector2d end = origin + d;
    const int ex = TiledGrid<std::uint8_t>::globalCell(end.x(), inv_res_);
    const int ey = TiledGrid<std::uint8_t>::globalCell(end.y(), inv_res_);
    cells.emplace_back(ex, ey);
    x0 = std::min(x0, ex);
    y0 = std::min(y0, ey);
    x1 = std::max(x1, ex);
    y1 = std::max(y1, ey);
  }
  if (step > 0) grid_.ensureGlobal(x0, y0, x1, y1);  // the bounding-box view only
  TileWriter<std::uint8_t> writer(grid_);
  for (const auto& c : cells) rayCast(writer, ox, oy, c.x(), c.y(), step);
}

// The cells from (x0, y0) to (x1, y1), global, without the end cell (the obstacle).
void FreeSpaceGrid::rayCast(TileWriter<std::uint8_t>& writer, int x0, int y0, int x1, int y1,
                            int step) {
  if (step > 0) {
    forEachLineCell(x0, y0, x1, y1, false, [&writer](int x, int y) {
      std::uint8_t& c = writer.ref(x, y);
      if (c < 255) ++c;
    });
  } else {
    forEachLineCell(x0, y0, x1, y1, false, [&writer](int x, int y) {
      std::uint8_t& c = writer.ref(x, y);
      if (c > 0 && c < 255) --c;
    });
  }
}

void FreeSpaceGrid::toSnapshot(MapSnapshot& s) const {
  s.free_resolution = config_.resolution;
  s.free_origin_x = grid_.originX();
  s.free_origin_y = grid_.originY();
  s.free_width = static_cast<std::uint32_t>(grid_.width());
  s.free_height = static_cast<std::uint32_t>(grid_.height());
  const std::size_t w = static_cast<std::size_t>(grid_.width());
  s.free_cells.assign(w * static_cast<std::size_t>(grid_.height()), 0);
  for (int y = 0; y < grid_.height(); ++y)
    grid_.readRow(grid_.minX(), grid_.minY() + y, grid_.width(),
                  s.free_cells.data() + static_cast<std::size_t>(y) * w);
}

void FreeSpaceGrid::fromSnapshot(const MapSnapshot& s) {
  if (!(s.free_resolution > 0.0) || !std::isfinite(s.free_resolution))
    throw std::invalid_argument("free-space resolution must be > 0");
  if (!std::isfinite(s.free_origin_x) || !std::isfinite(s.free_origin_y) ||
      std::abs(s.free_origin_x / s.free_resolution) > 1e8 ||
      std::abs(s.free_origin_y / s.free_resolution) > 1e8)
    throw std::invalid_argument("free-space origin is not finite or out of range");
  if (static_cast<std::size_t>(s.free_width) * s.free_height != s.free_cells.size())
    throw std::invalid_argument("free-space cell count does not match width * height");
  config_.resolution = s.free_resolution;
  inv_res_ = 1.0 / s.free_resolution;
  grid_ = TiledGrid<std::uint8_t>(s.free_resolution, 0, 64);
  GridWindow w;
  w.min_x = static_cast<int>(std::lround(s.free_origin_x * inv_res_));
  w.min_y = static_cast<int>(std::lround(s.free_origin_y * inv_res_));
  w.width = static_cast<int>(s.free_width);
  w.height = static_cast<int>(s.free_height);
  grid_.setWindow(w);
  // Tiles only where the file says observed (its never-observed cells read 0 anyway).
  TileWriter<std::uint8_t> writer(grid_);
  for (int y = 0; y < w.height; ++y) {
    const std::uint8_t* row = s.free_cells.data() + static_cast<std::size_t>(y) * s.free_width;
    for (int x = 0; x < w.width; ++x)
      if (row[x] != 0) writer.ref(w.min_x + x, w.min_y + y) = row[x];
  }
}

}  // namespace sparse_nav::core
