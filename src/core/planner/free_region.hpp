#pragma once
// The planner's view of the Delaunay triangulation as free space (private to the planner).
//
// A robot of radius r cannot cross a Delaunay edge shorter than 2 r: every point of the edge is
// within half its length of one of its two sites. So the triangles that one triangle reaches
// through edges at least 2 r long (its "free region") hold every place the robot can reach from
// there, whatever the path; walls drawn as sites closer than 2 r are a region's boundary. The
// regions are labelled once per map, and serve two queries:
//   - joins: a start or goal may only be joined to graph edges of its own region — at any
//     distance, and never to an edge behind a wall, however near (the planner still tests the
//     joining segment);
//   - channels: a chain of the region's triangles from a start to a goal (A* on the triangles),
//     whose crossed edges are the portals of a funnel path, for where no graph edge is reached.
// A graph component lies in one region (its edges keep clearance >= r along their length), so
// components carry their region's label.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/planner/funnel_path.hpp"
#include "sparse_nav/core/planner/planner_graph.hpp"
#include "sparse_nav/core/planner/triangle_mesh.hpp"

namespace sparse_nav::core {

class FreeRegion {
 public:
  FreeRegion() = default;
  /// Labels the regions of `mesh` for a robot of `radius` (m) and the graph's components.
  FreeRegion(const TriangleMesh& mesh, const std::vector<Eigen::Vector2d>& sites,
             const PlannerGraph& graph, double radius);

  /// The triangle containing p (walked from a nearby one), -1 outside the triangulation.
  int locate(const TriangleMesh& mesh, const std::vector<Eigen::Vector2d>& sites,
             const Eigen::Vector2d& p) const;
  /// The region label of p, -1 when p lies outside the triangulation.
  int regionOf(const TriangleMesh& mesh, const std::vector<Eigen::Vector2d>& sites,
               const Eigen::Vector2d& p) const;
  /// The region label of a graph component (-1 when its vertex lies outside the triangulation).
  int componentRegion(int component) const { return component_region_[component]; }
  /// True when some graph component lies in `region` (a label from regionOf, >= 0).
  bool regionHasGraph(int region) const { return region_has_graph_[region] != 0; }

  /// The Delaunay edges crossed by a short (through portal midpoints) chain of triangles from
  /// the one containing a to the one containing b, crossing only edges at least 2 * radius
  /// long, as funnel portals in travel order; nullopt when a or b lies outside the triangulation
  /// or in another region. Empty when a and b share a triangle.
  std::optional<std::vector<Portal>> channel(const TriangleMesh& mesh,
                                             const std::vector<Eigen::Vector2d>& sites,
                                             const Eigen::Vector2d& a,
                                             const Eigen::Vector2d& b) const;

 private:
  void buildHints(const TriangleMesh& mesh, const std::vector<Eigen::Vector2d>& sites);
  std::size_t hintCell(const Eigen::Vector2d& p) const;

  double gap2_ = 0.0;        ///< (2 radius)^2: the shortest passable Delaunay edge, squared
  std::vector<int> region_;  ///< per triangle
  std::vector<int> component_region_;
  std::vector<char> region_has_graph_;  ///< per region label
  /// Start triangles for locate: a coarse grid over the sites, each cell naming a triangle whose
  /// first corner lies in it (or, for a cell without one, the last such triangle in row order).
  std::vector<int> hints_;
  double hint_x0_ = 0.0, hint_y0_ = 0.0, hint_inv_cell_ = 1.0;
  int hint_width_ = 0, hint_height_ = 0;
};

}  // namespace sparse_nav::core
