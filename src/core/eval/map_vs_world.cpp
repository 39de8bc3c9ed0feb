#include "sparse_nav/core/eval/map_vs_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sparse_nav::core {

MapVsWorld compareMapToWorld(const std::vector<Eigen::Vector2d>& points,
                             const sim::OccupancyWorld& world, double phantom_distance) {
  MapVsWorld out;
  out.points = points.size();
  const int reach = static_cast<int>(std::ceil(phantom_distance / world.resolution)) + 1;
  double sq = 0.0;
  std::size_t counted = 0;
  for (const Eigen::Vector2d& p : points) {
    const int cx = static_cast<int>(std::floor((p.x() - world.origin_x) / world.resolution));
    const int cy = static_cast<int>(std::floor((p.y() - world.origin_y) / world.resolution));
    double best = std::numeric_limits<double>::infinity();
    for (int y = cy - reach; y <= cy + reach; ++y)
      for (int x = cx - reach; x <= cx + reach; ++x) {
        // Outside the grid counts as occupied, as in the simulator (its border is a wall the
        // laser sees through the world's openings).
        if (!world.cellOccupied(x, y)) continue;
        const double dx = world.origin_x + (x + 0.5) * world.resolution - p.x();
        const double dy = world.origin_y + (y + 0.5) * world.resolution - p.y();
        best = std::min(best, std::hypot(dx, dy));
      }
    if (best > phantom_distance) {
      ++out.phantom;
      continue;
    }
    sq += best * best;
    ++counted;
  }
  out.rmse_m = counted > 0 ? std::sqrt(sq / static_cast<double>(counted)) : 0.0;
  return out;
}

}  // namespace sparse_nav::core
