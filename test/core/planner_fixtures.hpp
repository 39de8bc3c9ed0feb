#pragma once
// Inline maps for the planner tests: walls as rows of points, like a sparse map's.

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "sparse_nav/core/free_mask.hpp"

namespace sparse_nav::core::test {

/// Points from a to b (both included) at most `step` apart.
inline void addWall(std::vector<Eigen::Vector2d>& sites, const Eigen::Vector2d& a,
                    const Eigen::Vector2d& b, double step = 0.1) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step - 1e-9)));
  for (int i = 0; i <= n; ++i) sites.push_back(a + (b - a) * (static_cast<double>(i) / n));
}

/// The outline of the axis-aligned box [x0, x1] x [y0, y1].
inline void addBox(std::vector<Eigen::Vector2d>& sites, double x0, double y0, double x1, double y1,
                   double step = 0.1) {
  addWall(sites, {x0, y0}, {x1, y0}, step);
  addWall(sites, {x1, y0}, {x1, y1}, step);
  addWall(sites, {x1, y1}, {x0, y1}, step);
  addWall(sites, {x0, y1}, {x0, y0}, step);
}

/// A 10 x 10 m room, walls sampled every 0.1 m.
inline std::vector<Eigen::Vector2d> room10() {
  std::vector<Eigen::Vector2d> sites;
  addBox(sites, 0.0, 0.0, 10.0, 10.0);
  return sites;
}

/// Two 5 x 5 rooms side by side ([0, 5] and [5, 10] in x), joined by a door of width
/// `door` (the gap between the last wall points, centred at y = 2.5) in the wall x = 5.
inline std::vector<Eigen::Vector2d> twoRooms(double door) {
  std::vector<Eigen::Vector2d> sites;
  addBox(sites, 0.0, 0.0, 10.0, 5.0, 0.05);
  addWall(sites, {5.0, 0.0}, {5.0, 2.5 - door / 2}, 0.05);
  addWall(sites, {5.0, 2.5 + door / 2}, {5.0, 5.0}, 0.05);
  return sites;
}

/// A mask over [x0, x1] x [y0, y1] (cells of `res`) whose cells are free where `is_free`.
template <typename Pred>
FreeMask makeMask(double x0, double y0, double x1, double y1, double res, Pred is_free) {
  FreeMask m;
  m.resolution = res;
  m.origin_x = x0;
  m.origin_y = y0;
  m.width = static_cast<int>(std::ceil((x1 - x0) / res));
  m.height = static_cast<int>(std::ceil((y1 - y0) / res));
  m.free.resize(static_cast<std::size_t>(m.width) * m.height);
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x)
      m.free[static_cast<std::size_t>(y) * m.width + x] =
          is_free(Eigen::Vector2d(x0 + (x + 0.5) * res, y0 + (y + 0.5) * res)) ? 1 : 0;
  return m;
}

}  // namespace sparse_nav::core::test
