#pragma once
// The shortest path with a clearance bound through the channel of a planned route (Lee &
// Preparata 1984; the "simple stupid funnel" form of Mononen 2010). A route along Voronoi edges
// crosses a sequence of Delaunay edges (sites p, q); with a clearance bound r each of them is a
// portal: the part of p-q at least r from both ends. The funnel algorithm finds the shortest
// path through the portals in order, i.e. the taut path of the route's homotopy class, in
// O(portals) amortised — where greedy shortcutting and string pulling (path_shortcut.hpp) stop
// at a local optimum when the taut path must bend round several corners that the Voronoi route
// passes far from.
//
// The portals only keep clearance from their own two sites, and a straight segment between two
// corners at exactly r from a site cuts that site's circle slightly; so the caller tests every
// segment of the result (VoronoiPlanner pushes a failing segment out from the site that is too
// close, and keeps its older shortcut when that does not help).

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "sparse_nav/core/planner/triangle_mesh.hpp"

namespace sparse_nav::core {

/// A crossed Delaunay edge: its sites left and right of the direction of travel.
struct Portal {
  int left = 0, right = 0;
};

/// The Delaunay edges `polyline` crosses, in order, with back-and-forth crossings of one edge
/// cancelled (the reduced channel). nullopt when a point is outside the triangulation or a walk
/// exceeds its step cap. Polylines that pass through a site are not expected (the planner's
/// have clearance >= robot radius); the walk then follows one side of it.
std::optional<std::vector<Portal>> channelPortals(const TriangleMesh& mesh,
                                                  const std::vector<Eigen::Vector2d>& sites,
                                                  const std::vector<Eigen::Vector2d>& polyline);

/// A portal as two points (left, right of travel).
struct PortalPoints {
  Eigen::Vector2d left, right;
};

/// The portals shrunk by `clearance` at both ends; one narrower than 2 * clearance becomes its
/// midpoint (a door: the path goes through its middle).
std::vector<PortalPoints> shrinkPortals(const std::vector<Portal>& portals,
                                        const std::vector<Eigen::Vector2d>& sites,
                                        double clearance);

/// Where a corner of a funnel path comes from: portals[portal].left or .right.
struct FunnelCorner {
  int portal = 0;
  bool left = false;
};

/// Shortest path from start to goal through `portals` in order: start, corners (portal end
/// points), goal. `corners`, when given, receives the source of each interior point.
std::vector<Eigen::Vector2d> funnelPath(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                        const std::vector<PortalPoints>& portals,
                                        std::vector<FunnelCorner>* corners = nullptr);

}  // namespace sparse_nav::core
