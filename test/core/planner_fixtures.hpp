#pragma once
// Inline maps for the planner tests: walls as rows of points, like a sparse map's.

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <vector>

#include "sparse_nav/core/planner/free_mask.hpp"
#include "sparse_nav/core/planner/voronoi_planner.hpp"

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

/// The planner's default configuration with a robot of `radius` (m).
inline VoronoiPlannerConfig plannerConfig(double radius = 0.25) {
  VoronoiPlannerConfig c;
  c.robot_radius = radius;
  return c;
}

/// A 12 x 8 m box with twelve 1.4 m walls at seeded random places and angles.
inline std::vector<Eigen::Vector2d> clutter(unsigned seed) {
  std::vector<Eigen::Vector2d> sites;
  addBox(sites, 0.0, 0.0, 12.0, 8.0, 0.2);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(0.5, 11.5), y(0.5, 7.5), a(0.0, M_PI);
  for (int k = 0; k < 12; ++k) {
    const Eigen::Vector2d c(x(rng), y(rng));
    const double t = a(rng);
    const Eigen::Vector2d d(std::cos(t), std::sin(t));
    addWall(sites, c - 0.7 * d, c + 0.7 * d, 0.2);
  }
  return sites;
}

}  // namespace sparse_nav::core::test
