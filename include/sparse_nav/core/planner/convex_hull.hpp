#pragma once
// Step 2 of the planner: the convex hull of the map points by Graham's scan in Andrew's
// monotone-chain variant (CGAL::ch_graham_andrew, O(n log n)), and an O(log n) containment test
// so that step 3 can drop Voronoi edges outside or crossing it.

#include <Eigen/Core>
#include <vector>

namespace sparse_nav::core {

/// Hull vertices counter-clockwise, without collinear points. Fewer than 3 for degenerate input.
std::vector<Eigen::Vector2d> convexHull(const std::vector<Eigen::Vector2d>& points);

/// A convex polygon (counter-clockwise, >= 3 vertices) with a point test by binary search over
/// the fan of triangles from vertex 0.
class ConvexPolygon {
 public:
  ConvexPolygon() = default;
  explicit ConvexPolygon(std::vector<Eigen::Vector2d> ccw_vertices);
  /// True when p is inside or within `tolerance` (m, approximately) of the boundary. An empty
  /// or degenerate polygon contains nothing.
  bool contains(const Eigen::Vector2d& p, double tolerance = 1e-9) const;
  const std::vector<Eigen::Vector2d>& vertices() const { return vertices_; }

 private:
  std::vector<Eigen::Vector2d> vertices_;
};

}  // namespace sparse_nav::core
