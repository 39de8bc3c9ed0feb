#include "sparse_nav/core/planner/free_mask.hpp"

namespace sparse_nav::core {

std::string FreeMask::validate() const {
  if (!(resolution > 0.0) || !std::isfinite(resolution))
    return "free mask resolution must be > 0 m, got " + std::to_string(resolution);
  if (!std::isfinite(origin_x) || !std::isfinite(origin_y) || !std::isfinite(origin_yaw))
    return "free mask origin must be finite";
  if (width < 0 || height < 0) return "free mask width/height must be >= 0";
  if (free.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
    return "free mask has " + std::to_string(free.size()) + " cells, width*height = " +
           std::to_string(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  return {};
}

FreeMask freeMaskFromGrid(const FreeSpaceGrid& grid) {
  const auto& g = grid.grid();
  FreeMask mask;
  mask.resolution = g.resolution();
  mask.origin_x = g.originX();
  mask.origin_y = g.originY();
  mask.width = g.width();
  mask.height = g.height();
  // The grid's bounding-box view, dense (the planner's mask is a dense window).
  const std::size_t w = static_cast<std::size_t>(g.width());
  mask.free.resize(w * static_cast<std::size_t>(g.height()));
  for (int y = 0; y < g.height(); ++y) {
    std::uint8_t* row = mask.free.data() + static_cast<std::size_t>(y) * w;
    g.readRow(g.minX(), g.minY() + y, g.width(), row);
    for (std::size_t x = 0; x < w; ++x) row[x] = row[x] > 0 ? 1 : 0;
  }
  return mask;
}

FreeMask freeMaskFromSnapshot(const MapSnapshot& s) {
  FreeMask mask;
  mask.resolution = s.free_resolution;
  mask.origin_x = s.free_origin_x;
  mask.origin_y = s.free_origin_y;
  mask.width = static_cast<int>(s.free_width);
  mask.height = static_cast<int>(s.free_height);
  mask.free.resize(s.free_cells.size());
  for (std::size_t i = 0; i < s.free_cells.size(); ++i) mask.free[i] = s.free_cells[i] > 0 ? 1 : 0;
  return mask;
}

}  // namespace sparse_nav::core
