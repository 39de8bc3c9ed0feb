#pragma once
// VoronoiPlanner's state after the build and the steps of one query (voronoi_planner.cpp builds
// and drives; planner_joins.cpp joins the ends to the graph; planner_funnel.cpp pulls routes
// taut; joined_graph.cpp searches the graph with the joins). Private to the planner library.

#include <optional>
#include <string>
#include <vector>

#include <tsl/robin_map.h>
#include <Eigen/Core>

#include "core/planner/chain_graph.hpp"
#include "core/planner/edge_index.hpp"
#include "core/planner/free_region.hpp"
#include "core/planner/funnel_path.hpp"
#include "core/planner/path_shortcut.hpp"
#include "core/planner/site_index.hpp"
#include "sparse_nav/core/planner/convex_hull.hpp"
#include "sparse_nav/core/planner/planner_graph.hpp"
#include "sparse_nav/core/planner/voronoi_diagram.hpp"
#include "sparse_nav/core/planner/voronoi_planner.hpp"

namespace sparse_nav::core {

/// printf-style message with up to four numbers.
std::string plannerMessage(const char* format, double a, double b = 0.0, double c = 0.0,
                           double d = 0.0);

/// The live obstacles of one query (plan's `avoid`): points the path keeps clear of as it does
/// of sites, and the graph edges they block (an edge with one within edgeClearance).
struct LiveAvoid {
  std::vector<Eigen::Vector2d> points;
  tsl::robin_map<int, std::vector<int>> blocked;  ///< chain -> blocked edge indices in it, sorted
  bool empty() const { return points.empty(); }
  /// True when every point lies at least `bound` from segment a-b.
  bool clear(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double bound) const;
  bool edgeBlocked(const ChainGraph& chains, int e) const;
  /// True when a blocked edge of `chain` has an index strictly between lo and hi.
  bool blockedBetween(int chain, int lo, int hi) const;
};

/// A point on a graph edge that an end of the query reaches by a clear straight segment.
struct GraphJoin {
  int edge = 0;
  Eigen::Vector2d point;
};

/// What a join search for one end found, for the reason when it found nothing.
struct GraphJoins {
  std::vector<GraphJoin> links;
  bool located = false;  ///< the end lies in a triangle (else every edge is a candidate)
  int tried = 0;         ///< candidates of its own region tried
  int blocked = 0;       ///< of those, joining segments that failed the clearance/free test
};

/// Why a query fails before any search.
struct PlanFailure {
  PlanStatus status;
  std::string reason;
};

struct VoronoiPlanner::Impl {
  VoronoiPlannerConfig config;
  std::optional<FreeMask> mask;
  double free_step = 0.05;
  std::vector<Eigen::Vector2d> sites;
  std::vector<VoronoiEdge> edges;
  std::vector<Eigen::Vector2d> hull_vertices;
  ConvexPolygon hull;
  PlannerGraph graph;
  ChainGraph chains;
  SiteIndex site_index;
  EdgeIndex edge_index;  ///< joins of points outside the triangulation
  TriangleMesh mesh;     ///< the Delaunay triangulation: joins, channels, the funnel shortcut
  FreeRegion region;
  PlannerBuildTimings timings;

  /// Observed free space at every sample of a-b (ends included); the hull without a mask
  /// (convex, so both ends inside suffice).
  bool freeAlong(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;
  bool insideMap(const Eigen::Vector2d& p) const {
    return mask ? mask->isFree(p) : hull.contains(p);
  }

  // --- planner_joins.cpp ---
  /// Non-finite input, an empty graph, an end in collision or outside the map.
  std::optional<PlanFailure> checkEnds(const Eigen::Vector2d& start,
                                       const Eigen::Vector2d& goal) const;
  /// The query's live obstacles: points within robot_radius of the start are left out (the
  /// robot stands there already; the controller's safety stop is their business).
  LiveAvoid makeAvoid(const std::vector<Eigen::Vector2d>& points,
                      const Eigen::Vector2d& start) const;
  /// The cap on a joining segment's length (m): +inf when max_connection_distance is 0.
  double connectionCap() const;
  /// The nearest reachable edge of each graph component around p (nearest component first):
  /// always the poster's "nearest edge", plus a way onto other parts of the graph when the
  /// nearest one is an island that does not lead to the goal. Only edges of p's free region
  /// (free_region.hpp) are candidates, at any distance; a point outside the triangulation
  /// (observed free space beyond the hull) considers every edge.
  GraphJoins connect(const Eigen::Vector2d& p, const LiveAvoid& avoid) const;
  /// Why an end reaches no graph edge (`channel`: what the funnel between the ends found).
  PlanFailure joinFailure(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                          const GraphJoins& start_joins, const GraphJoins& goal_joins,
                          const std::string& channel) const;

  // --- planner_funnel.cpp ---
  /// The taut path of the route `graph_path` through its Delaunay channel (funnel_path.hpp),
  /// every segment tested with `visible` and repaired; nullopt when that fails. `edge_bound` is
  /// the clearance the portals keep (the cone near start and goal is `visible`'s business).
  std::optional<std::vector<Eigen::Vector2d>> funnelShortcut(
      const std::vector<Eigen::Vector2d>& graph_path, const Eigen::Vector2d& start,
      const Eigen::Vector2d& goal, double edge_bound, const SegmentTest& visible) const;
  /// The taut path from start to goal through `portals` (in travel order), every segment tested
  /// with `visible` and repaired; nullopt when that fails.
  std::optional<std::vector<Eigen::Vector2d>> funnelThrough(const std::vector<Portal>& portals,
                                                            const Eigen::Vector2d& start,
                                                            const Eigen::Vector2d& goal,
                                                            double edge_bound,
                                                            const SegmentTest& visible) const;
  /// Appends b after a when a-b passes `visible`; else splits a-b at its point nearest to the
  /// site that is too close, pushed out to the bound (the chord of a funnel corner cuts the
  /// site's circle), and repairs both halves, at most `depth` halvings deep.
  bool repairSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double edge_bound,
                     const SegmentTest& visible, int depth,
                     std::vector<Eigen::Vector2d>& out) const;
  /// Exact minimum site distance along a polyline.
  double pathClearance(const std::vector<Eigen::Vector2d>& path) const;
  /// The segment test of one query at clearance `edge_bound`: free space, the sites and the
  /// live obstacles; near start or goal (closer to a wall than that) the bound is a cone that
  /// grows from the end's own clearance with the distance from it.
  SegmentTest visibility(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                         const LiveAvoid& avoid, double edge_bound) const;
};

}  // namespace sparse_nav::core
