#pragma once
// Step 1 of the planner: the Voronoi diagram of the map points as the dual of CGAL's
// Delaunay_triangulation_2 (Epick kernel). Each finite Voronoi edge is the dual of one Delaunay
// edge whose two triangles are both finite: it joins their circumcentres, and its generating
// sites are the Delaunay edge's end points, so its clearance is exact (see voronoiClearance).
// Rays (duals of hull edges) are skipped: they leave the convex hull, which step 3 prunes anyway.

#include <Eigen/Core>
#include <vector>

namespace sparse_nav::core {

struct VoronoiDiagram {
  std::vector<Eigen::Vector2d> sites;  ///< distinct finite input points (CGAL merges equal ones)
  std::vector<Eigen::Vector2d>
      vertices;  ///< circumcentres; coincident ones merged (cocircular sites)
  struct Edge {
    int u = 0, v = 0;            ///< into vertices; never equal
    int site_a = 0, site_b = 0;  ///< the generating sites (into sites)
    double clearance = 0.0;      ///< minimum distance to site_a/site_b along the edge (m)
  };
  std::vector<Edge> edges;
};

/// Minimum over the segment c1-c2 of the distance to site p, given that c1-c2 lies on the
/// bisector of p and q: every point x on that line has |x - p|^2 = |x - m|^2 + (|p - q| / 2)^2
/// with m the midpoint of p-q, so the minimum is at the point of the segment closest to m — its
/// interior where the segment crosses the Delaunay edge, else the nearer end.
double voronoiClearance(const Eigen::Vector2d& c1, const Eigen::Vector2d& c2,
                        const Eigen::Vector2d& p, const Eigen::Vector2d& q);

/// Builds the diagram. Non-finite points are dropped. Fewer than three non-collinear distinct
/// points give no edges (the triangulation has no faces).
VoronoiDiagram computeVoronoiDiagram(const std::vector<Eigen::Vector2d>& points);

/// Distance from p to the segment a-b.
double pointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                            const Eigen::Vector2d& b);
/// The point of segment a-b closest to p.
Eigen::Vector2d closestPointOnSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                                      const Eigen::Vector2d& b);

}  // namespace sparse_nav::core
