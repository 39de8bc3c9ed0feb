#include "sparse_nav/core/planner/voronoi_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <limits>
#include <stdexcept>

#include "core/planner/joined_graph.hpp"
#include "core/planner/planner_impl.hpp"
#include "sparse_nav/core/planner/voronoi_diagram.hpp"

namespace sparse_nav::core {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

std::string VoronoiPlannerConfig::validate() const {
  if (!(robot_radius > 0.0) || !std::isfinite(robot_radius))
    return "robot_radius must be > 0 m, got " + std::to_string(robot_radius);
  if (!(safety_margin >= 0.0) || !std::isfinite(safety_margin))
    return "safety_margin must be >= 0 m, got " + std::to_string(safety_margin);
  if (!(free_sample_step > 0.0) || !std::isfinite(free_sample_step))
    return "free_sample_step must be > 0 m, got " + std::to_string(free_sample_step);
  if (!(max_connection_distance >= 0.0) || !std::isfinite(max_connection_distance))
    return "max_connection_distance must be >= 0 m (0: no cap), got " +
           std::to_string(max_connection_distance);
  if (!(shortcut_step > 0.0) || !std::isfinite(shortcut_step))
    return "shortcut_step must be > 0 m, got " + std::to_string(shortcut_step);
  if (shortcut_pull_sweeps < 0)
    return "shortcut_pull_sweeps must be >= 0, got " + std::to_string(shortcut_pull_sweeps);
  if (!(shortcut_margin >= 0.0) || !std::isfinite(shortcut_margin))
    return "shortcut_margin must be >= 0 m, got " + std::to_string(shortcut_margin);
  if (shortcut_alternatives < 0)
    return "shortcut_alternatives must be >= 0, got " + std::to_string(shortcut_alternatives);
  if (!(alternative_penalty >= 1.0) || !std::isfinite(alternative_penalty))
    return "alternative_penalty must be >= 1, got " + std::to_string(alternative_penalty);
  if (max_connection_candidates < 1)
    return "max_connection_candidates must be >= 1, got " +
           std::to_string(max_connection_candidates);
  return {};
}

const char* toString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kEmptyMap:
      return "empty_map";
    case PlanStatus::kNonFiniteInput:
      return "non_finite_input";
    case PlanStatus::kStartInCollision:
      return "start_in_collision";
    case PlanStatus::kGoalInCollision:
      return "goal_in_collision";
    case PlanStatus::kStartOutsideMap:
      return "start_outside_map";
    case PlanStatus::kGoalOutsideMap:
      return "goal_outside_map";
    case PlanStatus::kStartNotConnectable:
      return "start_not_connectable";
    case PlanStatus::kGoalNotConnectable:
      return "goal_not_connectable";
    case PlanStatus::kNoPath:
      return "no_path";
  }
  return "unknown";
}

VoronoiPlanner::VoronoiPlanner(const std::vector<Eigen::Vector2d>& sites,
                               const VoronoiPlannerConfig& config,
                               std::optional<FreeMask> free_mask)
    : impl_(std::make_unique<Impl>()) {
  if (const std::string error = config.validate(); !error.empty())
    throw std::invalid_argument("VoronoiPlannerConfig: " + error);
  if (free_mask) {
    if (const std::string error = free_mask->validate(); !error.empty())
      throw std::invalid_argument("FreeMask: " + error);
  }
  Impl& m = *impl_;
  m.config = config;
  m.mask = std::move(free_mask);
  if (m.mask) m.free_step = std::min(config.free_sample_step, m.mask->resolution);
  const auto t_begin = Clock::now();

  // 1. Voronoi diagram (dual of the Delaunay triangulation) with exact edge clearances.
  auto t0 = Clock::now();
  VoronoiDiagram diagram = computeVoronoiDiagram(sites);
  m.sites = diagram.sites;
  m.mesh = std::move(diagram.mesh);
  m.timings.voronoi_ms = msSince(t0);

  // 2. Convex hull by Graham's scan (Andrew's monotone chain).
  t0 = Clock::now();
  m.hull_vertices = convexHull(m.sites);
  m.hull = ConvexPolygon(m.hull_vertices);
  m.timings.hull_ms = msSince(t0);

  // 3. Prune: outside/crossing the hull (a segment is inside a convex polygon iff both ends
  //    are), clearance below robot_radius + safety_margin, through unobserved space.
  t0 = Clock::now();
  std::vector<char> vertex_inside(diagram.vertices.size());
  for (std::size_t v = 0; v < diagram.vertices.size(); ++v)
    vertex_inside[v] = m.hull.contains(diagram.vertices[v]);
  m.edges.reserve(diagram.edges.size());
  const double required = config.edgeClearance();
  for (const auto& e : diagram.edges) {
    VoronoiEdge out;
    out.a = diagram.vertices[e.u];
    out.b = diagram.vertices[e.v];
    out.clearance = e.clearance;
    if (!vertex_inside[e.u] || !vertex_inside[e.v])
      out.state = EdgeState::kPrunedHull;
    else if (e.clearance < required)
      out.state = EdgeState::kPrunedClearance;
    else if (m.mask && !m.freeAlong(out.a, out.b))
      out.state = EdgeState::kPrunedFreeSpace;
    m.edges.push_back(out);
  }
  m.timings.prune_ms = msSince(t0);

  // 4. Graph over the kept edges (vertex ids = merged circumcentres), spatial indices.
  t0 = Clock::now();
  std::vector<int> id(diagram.vertices.size(), -1);
  std::vector<Eigen::Vector2d> vertices;
  std::vector<PlannerGraph::Edge> graph_edges;
  vertices.reserve(diagram.vertices.size());
  graph_edges.reserve(diagram.edges.size());
  for (std::size_t k = 0; k < diagram.edges.size(); ++k) {
    if (m.edges[k].state != EdgeState::kKept) continue;
    const auto& e = diagram.edges[k];
    for (int v : {e.u, e.v})
      if (id[v] < 0) {
        id[v] = static_cast<int>(vertices.size());
        vertices.push_back(diagram.vertices[v]);
      }
    graph_edges.push_back({id[e.u], id[e.v], (m.edges[k].b - m.edges[k].a).norm(), e.clearance});
  }
  m.graph = PlannerGraph(std::move(vertices), graph_edges);
  m.site_index = SiteIndex(m.sites, std::clamp(config.edgeClearance(), 0.1, 2.0));
  m.edge_index = EdgeIndex(m.graph);
  m.chains = ChainGraph(m.graph);
  m.timings.graph_ms = msSince(t0);

  // 5. Free regions of the triangulation (joins and channels, free_region.hpp).
  t0 = Clock::now();
  m.region = FreeRegion(m.mesh, m.sites, m.graph, config.robot_radius);
  m.timings.region_ms = msSince(t0);
  m.timings.total_ms = msSince(t_begin);
}

VoronoiPlanner::~VoronoiPlanner() = default;
VoronoiPlanner::VoronoiPlanner(VoronoiPlanner&&) noexcept = default;
VoronoiPlanner& VoronoiPlanner::operator=(VoronoiPlanner&&) noexcept = default;

const VoronoiPlannerConfig& VoronoiPlanner::config() const { return impl_->config; }
const std::optional<FreeMask>& VoronoiPlanner::freeMask() const { return impl_->mask; }
const std::vector<Eigen::Vector2d>& VoronoiPlanner::sites() const { return impl_->sites; }
const std::vector<VoronoiEdge>& VoronoiPlanner::edges() const { return impl_->edges; }
const std::vector<Eigen::Vector2d>& VoronoiPlanner::hull() const { return impl_->hull_vertices; }
const PlannerBuildTimings& VoronoiPlanner::buildTimings() const { return impl_->timings; }
const PlannerGraph& VoronoiPlanner::graph() const { return impl_->graph; }
double VoronoiPlanner::clearanceAt(const Eigen::Vector2d& p) const {
  return impl_->site_index.nearestDistance(p);
}
double VoronoiPlanner::segmentClearance(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  const double upper = std::min(clearanceAt(a), clearanceAt(b));
  return impl_->site_index.segmentClearance(a, b, upper);
}

PlanResult VoronoiPlanner::plan(const Eigen::Vector2d& start, const Eigen::Vector2d& goal) const {
  return plan(start, goal, {});
}

namespace {

/// The shortcut of a graph route: the funnel through its Delaunay channel, else a greedy
/// shortcut of the densified route and string pulling round the inside of the bends. (Greedy
/// from both ends and keeping the shorter gained < 1 % on top of the pulling for ~15 % more
/// time; bench/RESULTS.md.)
std::vector<Eigen::Vector2d> shortenRoute(const VoronoiPlanner::Impl& m,
                                          const std::vector<Eigen::Vector2d>& graph_path,
                                          const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                          double edge_bound, const SegmentTest& visible) {
  if (auto taut = m.funnelShortcut(graph_path, start, goal, edge_bound, visible))
    return *std::move(taut);
  return pullTaut(shortcutPath(densifyPath(graph_path, m.config.shortcut_step), visible), visible,
                  m.config.shortcut_pull_sweeps);
}

/// r.path: the shortest taut path over the route `found` and its alternatives. The graph's
/// shortest route is not always the one whose taut path is shortest: a route along the medial
/// axis of open space is long on the graph and short when pulled (a block passed on its far
/// side). Alternative routes: A* again with the edges of the routes found so far made longer,
/// each shortcut too; the shortest taut path wins (and its route becomes path_unshortcut).
void shortenOverRoutes(const VoronoiPlanner::Impl& m, const JoinedGraph& joined,
                       const GraphPath& found, std::vector<double> scale,
                       const Eigen::Vector2d& start, const Eigen::Vector2d& goal, double edge_bound,
                       const SegmentTest& visible, PlanResult& r) {
  r.path = shortenRoute(m, r.path_unshortcut, start, goal, edge_bound, visible);
  r.length = pathLength(r.path);
  std::vector<std::vector<int>> routes{found.edges};
  for (int alt = 0; alt < m.config.shortcut_alternatives; ++alt) {
    if (scale.empty()) scale.assign(joined.chainEdgeCount(), 1.0);
    for (int e : routes.back())
      if (e >= 0 && std::isfinite(scale[e])) scale[e] = m.config.alternative_penalty;
    const GraphPath other = joined.search(scale);
    if (!other.found || std::find(routes.begin(), routes.end(), other.edges) != routes.end()) break;
    routes.push_back(other.edges);
    std::vector<Eigen::Vector2d> other_graph_path;
    joined.expand(other, other_graph_path);
    std::vector<Eigen::Vector2d> other_path =
        shortenRoute(m, other_graph_path, start, goal, edge_bound, visible);
    const double other_length = pathLength(other_path);
    if (other_length < r.length - 1e-9) {
      r.path = std::move(other_path);
      r.length = other_length;
      r.path_unshortcut = std::move(other_graph_path);
      r.length_unshortcut = pathLength(r.path_unshortcut);
    }
  }
  r.min_clearance = m.pathClearance(r.path);
}

/// Where an end reaches no graph edge (an open region whose medial axis is pruned, or a cap on
/// the join): the taut path through the triangles between start and goal, at the graph's own
/// clearance; else the precise reason. `r` gets the path, or status and reason.
void planThroughChannel(const VoronoiPlanner::Impl& m, const Eigen::Vector2d& start,
                        const Eigen::Vector2d& goal, const LiveAvoid& avoid,
                        const GraphJoins& start_joins, const GraphJoins& goal_joins,
                        PlanResult& r) {
  const auto t0 = Clock::now();
  const auto portals = m.region.channel(m.mesh, m.sites, start, goal);
  const double channel_bound = m.config.edgeClearance() - 1e-9;
  if (portals) {
    if (auto path = m.funnelThrough(*portals, start, goal, channel_bound,
                                    m.visibility(start, goal, avoid, channel_bound))) {
      r.path = r.path_unshortcut = *std::move(path);
      r.length = r.length_unshortcut = pathLength(r.path);
      r.min_clearance = std::min(m.pathClearance(r.path), pathDistance(r.path, avoid.points));
      r.shortcut_ms = msSince(t0);
      r.status = PlanStatus::kOk;
      return;
    }
  }
  const std::string channel =
      portals ? plannerMessage(
                    ", and the funnel through the %.0f triangles between start and "
                    "goal does not keep clearance >= %.3f m",
                    static_cast<double>(portals->size() + 1), m.config.edgeClearance())
              : std::string(
                    ", and no chain of triangles with gaps >= 2 x robot_radius joins "
                    "start and goal");
  PlanFailure failure = m.joinFailure(start, goal, start_joins, goal_joins, channel);
  r.status = failure.status;
  r.reason = std::move(failure.reason);
}

}  // namespace

PlanResult VoronoiPlanner::plan(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                const std::vector<Eigen::Vector2d>& avoid_points) const {
  const Impl& m = *impl_;
  const auto t_begin = Clock::now();
  PlanResult r;
  const auto finish = [&]() {
    r.total_ms = msSince(t_begin);
    return r;
  };
  const auto fail = [&](PlanStatus status, std::string reason) {
    r.status = status;
    r.reason = std::move(reason);
    return finish();
  };
  if (auto failure = m.checkEnds(start, goal))
    return fail(failure->status, std::move(failure->reason));
  const double radius = m.config.robot_radius;
  const LiveAvoid avoid = m.makeAvoid(avoid_points, start);
  if (!avoid.clear(goal, goal, radius))
    return fail(PlanStatus::kGoalInCollision,
                plannerMessage("goal (%.3f, %.3f) is closer than robot_radius %.3f m to a live "
                               "obstacle",
                               goal.x(), goal.y(), radius));

  if ((goal - start).norm() <= 1e-9) {  // already there: no detour to the graph and back
    r.path = r.path_unshortcut = {start, goal};
    r.min_clearance = m.site_index.nearestDistance(start);
    r.status = PlanStatus::kOk;
    return finish();
  }
  const double edge_bound = m.config.edgeClearance() + m.config.shortcut_margin - 1e-9;
  const SegmentTest visible = m.visibility(start, goal, avoid, edge_bound);

  // In sight of each other: the straight segment is the shortest path there is. (The graph
  // route can wind round a small obstacle beside the two, e.g. a post in an open room, and the
  // taut path keeps the route's side of it.)
  if (m.config.shortcut && visible(start, goal)) {
    r.path = r.path_unshortcut = {start, goal};
    r.length = r.length_unshortcut = (goal - start).norm();
    r.min_clearance = std::min(m.pathClearance(r.path), pathDistance(r.path, avoid.points));
    r.status = PlanStatus::kOk;
    return finish();
  }

  // Join start and goal to the graph, else plan through the triangles between them.
  auto t0 = Clock::now();
  const GraphJoins start_joins = m.connect(start, avoid);
  const GraphJoins goal_joins = m.connect(goal, avoid);
  r.connect_ms = msSince(t0);
  if (start_joins.links.empty() || goal_joins.links.empty()) {
    planThroughChannel(m, start, goal, avoid, start_joins, goal_joins, r);
    return finish();
  }

  // A* on the contracted graph with the joins (joined_graph.hpp); chains with a blocked edge
  // are out of this search (an infinite length).
  t0 = Clock::now();
  const JoinedGraph joined(m.graph, m.chains, m.site_index, avoid, start, goal, start_joins.links,
                           goal_joins.links);
  const std::vector<double> scale = joined.blockedScale();
  const GraphPath found = joined.search(scale);
  r.astar_ms = msSince(t0);
  if (!found.found)
    return fail(PlanStatus::kNoPath,
                plannerMessage("no path: start (%.3f, %.3f) and goal (%.3f, %.3f) are on parts "
                               "of the Voronoi graph that do not meet at this clearance",
                               start.x(), start.y(), goal.x(), goal.y()));

  // The route back into Voronoi vertices, then its shortcut.
  t0 = Clock::now();
  const double unshortcut_clearance = joined.expand(found, r.path_unshortcut);
  r.length_unshortcut = pathLength(r.path_unshortcut);
  if (m.config.shortcut) {
    shortenOverRoutes(m, joined, found, scale, start, goal, edge_bound, visible, r);
  } else {
    r.path = r.path_unshortcut;
    r.min_clearance = unshortcut_clearance;
  }
  r.length = pathLength(r.path);
  if (!avoid.empty())
    r.min_clearance = std::min(r.min_clearance, pathDistance(r.path, avoid.points));
  r.shortcut_ms = msSince(t0);
  r.status = PlanStatus::kOk;
  return finish();
}

}  // namespace sparse_nav::core
