#include "sparse_nav/core/planner/triangle_mesh.hpp"

#include <cmath>

namespace sparse_nav::core {

int TriangleMesh::locate(const std::vector<Eigen::Vector2d>& sites, const Eigen::Vector2d& p,
                         int hint) const {
  if (corners.empty() || !std::isfinite(p.x()) || !std::isfinite(p.y())) return -1;
  int t = hint >= 0 && hint < static_cast<int>(corners.size()) ? hint : 0;
  // Visibility walk: cross any edge that has p strictly outside. On a Delaunay triangulation it
  // cannot cycle; starting edges rotate so that a walk does not favour one side. The hull is
  // convex, so a p inside never asks to leave it.
  const std::size_t cap = 4 * corners.size() + 16;
  for (std::size_t step = 0; step < cap; ++step) {
    const auto& c = corners[t];
    int next = -2;
    for (int k = 0; k < 3; ++k) {
      const int i = (k + static_cast<int>(step)) % 3;
      const Eigen::Vector2d& a = sites[c[(i + 1) % 3]];
      const Eigen::Vector2d& b = sites[c[(i + 2) % 3]];
      if (orientation(a, b, p) < 0.0) {
        next = neighbours[t][i];
        break;
      }
    }
    if (next == -2) return t;  // inside or on the boundary
    if (next < 0) return -1;   // outside the hull
    t = next;
  }
  return -1;
}

}  // namespace sparse_nav::core
