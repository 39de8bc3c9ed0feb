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
  return grid_.atGlobal(GrowingGrid<std::uint8_t>::globalCell(p.x(), inv_res_),
                        GrowingGrid<std::uint8_t>::globalCell(p.y(), inv_res_));
}

void FreeSpaceGrid::addScan(const Eigen::Vector2d& origin,
                            const std::vector<Eigen::Vector2d>& ends) {
  if (ends.empty()) return;
  const int ox = GrowingGrid<std::uint8_t>::globalCell(origin.x(), inv_res_);
  const int oy = GrowingGrid<std::uint8_t>::globalCell(origin.y(), inv_res_);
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
    const int ex = GrowingGrid<std::uint8_t>::globalCell(end.x(), inv_res_);
    const int ey = GrowingGrid<std::uint8_t>::globalCell(end.y(), inv_res_);
    cells.emplace_back(ex, ey);
    x0 = std::min(x0, ex);
    y0 = std::min(y0, ey);
    x1 = std::max(x1, ex);
    y1 = std::max(y1, ey);
  }
  grid_.ensureGlobal(x0, y0, x1, y1);
  for (const auto& c : cells) rayCast(ox, oy, c.x(), c.y());
}

// The cells from (x0, y0) to (x1, y1), global, without the end cell (the obstacle).
void FreeSpaceGrid::rayCast(int x0, int y0, int x1, int y1) {
  forEachLineCell(x0, y0, x1, y1, false, [this](int x, int y) {
    std::uint8_t& c = grid_.refGlobalUnchecked(x, y);
    if (c < 255) ++c;
  });
}

void FreeSpaceGrid::toSnapshot(MapSnapshot& s) const {
  s.free_resolution = config_.resolution;
  s.free_origin_x = grid_.originX();
  s.free_origin_y = grid_.originY();
  s.free_width = static_cast<std::uint32_t>(grid_.width());
  s.free_height = static_cast<std::uint32_t>(grid_.height());
  s.free_cells.assign(grid_.data(), grid_.data() + static_cast<std::size_t>(grid_.width()) *
                                                       static_cast<std::size_t>(grid_.height()));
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
  grid_ = GrowingGrid<std::uint8_t>(s.free_resolution, 0, 64);
  const int min_x = static_cast<int>(std::lround(s.free_origin_x * inv_res_));
  const int min_y = static_cast<int>(std::lround(s.free_origin_y * inv_res_));
  grid_.assign(min_x, min_y, static_cast<int>(s.free_width), static_cast<int>(s.free_height),
               s.free_cells);
}

}  // namespace sparse_nav::core
