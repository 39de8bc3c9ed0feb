#pragma once
// Step 1 of the planner: the Voronoi diagram of the map points as the dual of CGAL's
// Delaunay_triangulation_2 (Epick kernel). Each finite Voronoi edge is the dual of one Delaunay
// edge whose two triangles are both finite: it joins their circumcentres, and its generating
// sites are the Delaunay edge's end points, so its clearance is exact up to a ~1e-9 m slack.
// Rays (duals of hull edges) are skipped: they leave the convex hull, which step 3 prunes anyway.
//
// Speed: the sites of a map_server map are cell centres on a lattice, so every lattice square
// has four cocircular sites and every wall row is collinear; CGAL's filtered predicates then
// fall back to exact arithmetic for most in-circle tests. So the triangulation is built from the
// sites each moved by at most kVoronoiJitter (1e-10 m, a hash of the coordinates: deterministic,
// equal points move alike), which makes those tests decidable in doubles. Circumcentres that the
// jitter split apart by less than kVoronoiMerge are merged again into one vertex. Clearances
// are measured on the stored segments against the true sites, minus a slack that makes them a
// lower bound (see Edge::clearance), so the clearance guarantee holds to the metre.

#include <Eigen/Core>
#include <vector>

#include "sparse_nav/core/planner/triangle_mesh.hpp"

namespace sparse_nav::core {

/// Largest per-axis displacement of a site in the triangulation (m). Far above the relative
/// error of CGAL's static filters at indoor map scales (~1e-15 of the site spacing), far below
/// anything a robot notices, and representable at |x| < 1e4 m (ulp < 2e-12 m).
constexpr double kVoronoiJitter = 1e-10;
/// Circumcentres closer than this (m) are one Voronoi vertex: the jitter moves the centres of
/// cocircular sites apart by kVoronoiJitter times a shape factor (~ long / short side of the
/// triangles, ~1e3 at most on indoor maps).
constexpr double kVoronoiMerge = 1e-6;

struct VoronoiDiagram {
  std::vector<Eigen::Vector2d> sites;  ///< distinct finite input points (CGAL merges equal ones)
  std::vector<Eigen::Vector2d>
      vertices;  ///< circumcentres; coincident ones merged (cocircular sites)
  struct Edge {
    int u = 0, v = 0;            ///< into vertices; never equal
    int site_a = 0, site_b = 0;  ///< the generating sites (into sites)
    /// Minimum distance along u-v to site_a/site_b (m), minus 2 (sqrt(2) kVoronoiJitter + s),
    /// s = how far merging moved u or v: along the jittered edge no jittered site is nearer
    /// than the two generators, so no true site is nearer than this value — a lower bound on
    /// the exact clearance against every site, below it by at most ~1e-9 m (~2e-6 m at merged
    /// vertices).
    double clearance = 0.0;
  };
  std::vector<Edge> edges;
  /// The Delaunay triangulation itself (of the true sites' indices; built on the jittered ones).
  TriangleMesh mesh;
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
