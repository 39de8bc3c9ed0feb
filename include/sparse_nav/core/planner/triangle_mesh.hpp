#pragma once
// The Delaunay triangulation of the planner's sites in plain arrays (no CGAL types), kept with
// the Voronoi diagram so that a query can walk a path through the triangles it crosses: the
// crossed Delaunay edges are the "portals" a taut path must pass through (funnel_path.hpp).

#include <Eigen/Core>
#include <array>
#include <vector>

namespace sparse_nav::core {

/// Twice the signed area of the triangle a, b, c: > 0 when c is left of a -> b.
inline double orientation(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                          const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

struct TriangleMesh {
  /// Site indices of each finite triangle, counter-clockwise.
  std::vector<std::array<int, 3>> corners;
  /// neighbours[t][i]: the triangle across the edge opposite corner i, -1 beyond the hull.
  std::vector<std::array<int, 3>> neighbours;

  bool empty() const { return corners.empty(); }
  /// The triangle containing p (on its boundary counts), by a visibility walk from `hint`
  /// (any triangle; 0 when out of range): -1 when p is outside the hull, non-finite, or the walk
  /// does not end within a step cap.
  int locate(const std::vector<Eigen::Vector2d>& sites, const Eigen::Vector2d& p,
             int hint = 0) const;
};

}  // namespace sparse_nav::core
