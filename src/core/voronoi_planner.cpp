#include "sparse_nav/core/voronoi_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <limits>
#include <stdexcept>

#include <tsl/robin_map.h>
#include "free_region.hpp"
#include "sparse_nav/core/chain_graph.hpp"
#include "sparse_nav/core/convex_hull.hpp"
#include "sparse_nav/core/edge_index.hpp"
#include "sparse_nav/core/funnel_path.hpp"
#include "sparse_nav/core/path_shortcut.hpp"
#include "sparse_nav/core/planner_graph.hpp"
#include "sparse_nav/core/site_index.hpp"
#include "sparse_nav/core/voronoi_diagram.hpp"

namespace sparse_nav::core {
namespace {

/// Piece length for the clearance cone near a start or goal closer to a wall than the edges.
constexpr double kConePiece = 0.1;  // m
/// The funnel's portals keep this much more than the bound (m), so that few of its corners
/// need pushing out (Impl::repairSegment).
constexpr double kFunnelSlack = 0.005;
/// How far past the bound a repaired corner is pushed (m).
constexpr double kPushSlack = 1e-4;
/// Funnel reruns after moving portal ends off third sites before it gives up on the route.
constexpr int kFunnelRounds = 8;
/// Halvings of one funnel segment before the funnel gives up on the route.
constexpr int kRepairDepth = 6;

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), format, a, b, c, d);
  return buffer;
}

bool finite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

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

/// Candidates examined after the first reachable edge (see Impl::connect).
constexpr int kExtraCandidates = 24;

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
  bool freeAlong(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
    if (!mask) return hull.contains(a) && hull.contains(b);
    const double length = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(length / free_step)));
    // The samples a + (b - a) i / n, interpolated in cell units (the transform is affine).
    const Eigen::Vector2d ca = mask->cellCoordinates(a), d = mask->cellCoordinates(b) - ca;
    for (int i = 0; i <= n; ++i)
      if (!mask->isFreeAtCell(ca + d * (static_cast<double>(i) / n))) return false;
    return true;
  }
  bool insideMap(const Eigen::Vector2d& p) const {
    return mask ? mask->isFree(p) : hull.contains(p);
  }

  /// The live obstacles of one query (plan's `avoid`): points the path keeps clear of as it
  /// does of sites, and the graph edges they block (an edge with one within edgeClearance).
  struct Avoid {
    std::vector<Eigen::Vector2d> points;
    tsl::robin_map<int, std::vector<int>> blocked;  ///< chain -> blocked edge indices in it, sorted
    bool empty() const { return points.empty(); }
    /// True when every point lies at least `bound` from segment a-b.
    bool clear(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double bound) const {
      for (const auto& q : points)
        if (pointSegmentDistance(q, a, b) < bound) return false;
      return true;
    }
    bool edgeBlocked(const ChainGraph& chains, int e) const {
      const auto it = blocked.find(chains.chainOf(e));
      return it != blocked.end() &&
             std::binary_search(it->second.begin(), it->second.end(), chains.indexInChain(e));
    }
    /// True when a blocked edge of `chain` has an index strictly between lo and hi.
    bool blockedBetween(int chain, int lo, int hi) const {
      const auto it = blocked.find(chain);
      if (it == blocked.end()) return false;
      const auto k = std::upper_bound(it->second.begin(), it->second.end(), lo);
      return k != it->second.end() && *k < hi;
    }
  };
  /// The query's live obstacles: points within robot_radius of the start are left out (the
  /// robot stands there already; the controller's safety stop is their business).
  Avoid makeAvoid(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& start) const {
    Avoid out;
    for (const auto& q : points)
      if (finite(q) && (q - start).norm() >= config.robot_radius) out.points.push_back(q);
    for (const auto& q : out.points)
      edge_index.visitByDistance(graph, q, config.edgeClearance(),
                                 [&](int e, double, const Eigen::Vector2d&) {
                                   out.blocked[chains.chainOf(e)].push_back(chains.indexInChain(e));
                                   return true;
                                 });
    for (auto it = out.blocked.begin(); it != out.blocked.end(); ++it) {
      auto& v = it.value();
      std::sort(v.begin(), v.end());
      v.erase(std::unique(v.begin(), v.end()), v.end());
    }
    return out;
  }

  struct Connection {
    int edge = 0;
    Eigen::Vector2d point;
  };
  /// What a join search for one end found, for the reason when it found nothing.
  struct Joins {
    std::vector<Connection> links;
    bool located = false;  ///< the end lies in a triangle (else every edge is a candidate)
    int tried = 0;         ///< candidates of its own region tried
    int blocked = 0;       ///< of those, joining segments that failed the clearance/free test
  };
  /// The cap on a joining segment's length (m): +inf when max_connection_distance is 0.
  double connectionCap() const {
    return config.max_connection_distance > 0.0 ? config.max_connection_distance
                                                : std::numeric_limits<double>::infinity();
  }
  /// The nearest reachable edge of each graph component around p (nearest component first):
  /// always the poster's "nearest edge", plus a way onto other parts of the graph when the
  /// nearest one is an island that does not lead to the goal. Only edges of p's free region
  /// (free_region.hpp) are candidates, at any distance; a point outside the triangulation
  /// (observed free space beyond the hull) considers every edge.
  Joins connect(const Eigen::Vector2d& p, const Avoid& avoid) const {
    Joins out;
    const int own = region.regionOf(mesh, sites, p);
    out.located = own >= 0;
    if (out.located && !region.regionHasGraph(own)) return out;  // nothing to search for
    std::vector<int> components;
    int first_found = 0;
    edge_index.visitByDistance(
        graph, p, connectionCap(), [&](int e, double, const Eigen::Vector2d& q) {
          const int component = graph.component(graph.edges()[e].u);
          if (out.located && region.componentRegion(component) != own) return true;
          if (++out.tried > config.max_connection_candidates) return false;
          // Past the nearest reachable edge, only a few more candidates: enough to step onto
          // a neighbouring part of the graph, without paying for every edge of the region.
          if (!out.links.empty() && out.tried > first_found + kExtraCandidates) return false;
          if (std::find(components.begin(), components.end(), component) != components.end())
            return true;
          if (!avoid.empty() && avoid.edgeBlocked(chains, e)) {
            ++out.blocked;
            return true;
          }
          if (site_index.segmentIsClear(p, q, config.robot_radius) && freeAlong(p, q) &&
              avoid.clear(p, q, config.robot_radius)) {
            if (out.links.empty()) first_found = out.tried;
            out.links.push_back({e, q});
            components.push_back(component);
          } else {
            ++out.blocked;
          }
          return true;
        });
    return out;
  }

  /// The taut path of the route `graph_path` through its Delaunay channel (funnel_path.hpp),
  /// every segment tested with `visible` and repaired; nullopt when that fails. `edge_bound` is
  /// the clearance the portals keep (the cone near start and goal is `visible`'s business).
  std::optional<std::vector<Eigen::Vector2d>> funnelShortcut(
      const std::vector<Eigen::Vector2d>& graph_path, const Eigen::Vector2d& start,
      const Eigen::Vector2d& goal, double edge_bound, const SegmentTest& visible) const {
    const auto portals = channelPortals(mesh, sites, graph_path);
    if (!portals) return std::nullopt;
    return funnelThrough(*portals, start, goal, edge_bound, visible);
  }

  /// The taut path from start to goal through `portals` (in travel order), every segment tested
  /// with `visible` and repaired; nullopt when that fails.
  std::optional<std::vector<Eigen::Vector2d>> funnelThrough(const std::vector<Portal>& portals,
                                                            const Eigen::Vector2d& start,
                                                            const Eigen::Vector2d& goal,
                                                            double edge_bound,
                                                            const SegmentTest& visible) const {
    // A portal keeps clearance from its own two sites only: where a corner comes too close to a
    // third one, its end moves inward along the portal until it clears that site, and the
    // funnel runs again.
    const double need = edge_bound + kFunnelSlack;
    std::vector<PortalPoints> gates = shrinkPortals(portals, sites, need);
    std::vector<FunnelCorner> sources;
    std::vector<Eigen::Vector2d> corners;
    for (int round = 0;; ++round) {
      corners = funnelPath(start, goal, gates, &sources);
      bool moved = false;
      for (const FunnelCorner& c : sources) {
        PortalPoints& g = gates[c.portal];
        Eigen::Vector2d& end = c.left ? g.left : g.right;
        Eigen::Vector2d site;
        // The nearest site to the point `end` (a segment of length 0).
        const double d = site_index.nearestSiteToSegment(end, end, edge_bound, &site);
        if (d >= edge_bound) continue;
        if (round == kFunnelRounds) return std::nullopt;
        const Eigen::Vector2d& other = c.left ? g.right : g.left;
        const double span = (other - end).norm();
        if (!(span > 1e-9)) return std::nullopt;  // collapsed and still too close
        // The point end + t u (u towards the other end) at distance `need` from the site.
        const Eigen::Vector2d u = (other - end) / span, w = end - site;
        const double b = w.dot(u), disc = b * b - w.squaredNorm() + need * need;
        const double t = -b + std::sqrt(std::max(0.0, disc));
        end = t < span ? Eigen::Vector2d(end + t * u) : Eigen::Vector2d(other);
        moved = true;
      }
      if (!moved) break;
    }
    std::vector<Eigen::Vector2d> out{corners.front()};
    for (std::size_t k = 1; k < corners.size(); ++k)
      if (!repairSegment(out.back(), corners[k], edge_bound, visible, kRepairDepth, out))
        return std::nullopt;
    return shortcutPath(out, visible);
  }

  /// Appends b after a when a-b passes `visible`; else splits a-b at its point nearest to the
  /// site that is too close, pushed out to the bound (the chord of a funnel corner cuts the
  /// site's circle), and repairs both halves, at most `depth` halvings deep.
  bool repairSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double edge_bound,
                     const SegmentTest& visible, int depth,
                     std::vector<Eigen::Vector2d>& out) const {
    if (visible(a, b)) {
      out.push_back(b);
      return true;
    }
    if (depth == 0) return false;
    const double need = edge_bound + kPushSlack;
    Eigen::Vector2d site;
    const double d = site_index.nearestSiteToSegment(a, b, need, &site);
    if (!(d > 1e-9) || d >= need) return false;  // not a clearance failure: free space
    const Eigen::Vector2d t = closestPointOnSegment(site, a, b);
    const Eigen::Vector2d pushed = site + (t - site) * (need / d);
    if ((pushed - a).norm() < 1e-6 || (pushed - b).norm() < 1e-6) return false;
    return repairSegment(a, pushed, edge_bound, visible, depth - 1, out) &&
           repairSegment(pushed, b, edge_bound, visible, depth - 1, out);
  }

  /// Exact minimum site distance along a polyline.
  double pathClearance(const std::vector<Eigen::Vector2d>& path) const {
    if (path.empty()) return 0.0;
    double best = site_index.nearestDistance(path.front());
    for (std::size_t i = 1; i < path.size(); ++i)
      best = site_index.segmentClearance(path[i - 1], path[i], best);
    return best;
  }
};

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
  m.graph = PlannerGraph(std::move(vertices), std::move(graph_edges));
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

PlanResult VoronoiPlanner::plan(const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                const std::vector<Eigen::Vector2d>& avoid_points) const {
  const Impl& m = *impl_;
  const auto t_begin = Clock::now();
  PlanResult r;
  const auto fail = [&](PlanStatus status, std::string reason) {
    r.status = status;
    r.reason = std::move(reason);
    r.total_ms = msSince(t_begin);
    return r;
  };
  if (!finite(start) || !finite(goal))
    return fail(PlanStatus::kNonFiniteInput, "start or goal has a non-finite coordinate");
  if (m.graph.edgeCount() == 0)
    return fail(PlanStatus::kEmptyMap,
                m.sites.size() < 3
                    ? fmt("the map has %.0f distinct points; a Voronoi graph needs 3 or more",
                          static_cast<double>(m.sites.size()))
                    : fmt("no Voronoi edge of the %.0f map points has clearance >= %.3f m inside "
                          "the hull and observed free space",
                          static_cast<double>(m.sites.size()), m.config.edgeClearance()));
  const double radius = m.config.robot_radius;
  const struct {
    const Eigen::Vector2d& p;
    const char* name;
    PlanStatus collision, outside;
  } ends[] = {{start, "start", PlanStatus::kStartInCollision, PlanStatus::kStartOutsideMap},
              {goal, "goal", PlanStatus::kGoalInCollision, PlanStatus::kGoalOutsideMap}};
  for (const auto& end : ends) {
    const double clearance = m.site_index.nearestDistance(end.p);
    if (clearance < radius)
      return fail(end.collision,
                  std::string(end.name) +
                      fmt(" (%.3f, %.3f) is %.3f m from the nearest map point, closer than "
                          "robot_radius %.3f m",
                          end.p.x(), end.p.y(), clearance, radius));
    if (!m.insideMap(end.p))
      return fail(end.outside,
                  std::string(end.name) +
                      fmt(" (%.3f, %.3f) is outside the observed map", end.p.x(), end.p.y()) +
                      (m.mask ? " (not in observed free space)" : " (outside the convex hull)"));
  }
  const Impl::Avoid avoid = m.makeAvoid(avoid_points, start);
  if (!avoid.clear(goal, goal, radius))
    return fail(PlanStatus::kGoalInCollision,
                fmt("goal (%.3f, %.3f) is closer than robot_radius %.3f m to a live obstacle",
                    goal.x(), goal.y(), radius));

  if ((goal - start).norm() <= 1e-9) {  // already there: no detour to the graph and back
    r.path = r.path_unshortcut = {start, goal};
    r.min_clearance = m.site_index.nearestDistance(start);
    r.status = PlanStatus::kOk;
    r.total_ms = msSince(t_begin);
    return r;
  }

  // Keep the bound the graph path meets: edgeClearance everywhere, except that where start or
  // goal stand closer to a wall than that, the path may leave them at their clearance and must
  // gain clearance as fast as it moves away (a cone: bound = clearance at the end + distance
  // from it). A single global "min of the two" bound would let string pulling hug every wall
  // of the route at the start's clearance.
  const double edge_bound = m.config.edgeClearance() + m.config.shortcut_margin - 1e-9;
  const double start_clearance = m.site_index.nearestDistance(start) - 1e-9;
  const double goal_clearance = m.site_index.nearestDistance(goal) - 1e-9;
  const auto visibleWith = [&](double edge_bound) {
    return [&, edge_bound](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      if (!m.freeAlong(a, b)) return false;
      // Lowest bound on a-b: at its point nearest to start or goal (bound varies by <= length).
      const double lo = std::min({edge_bound, start_clearance + pointSegmentDistance(start, a, b),
                                  goal_clearance + pointSegmentDistance(goal, a, b)});
      if (lo >= edge_bound)
        return m.site_index.segmentIsClear(a, b, edge_bound) && avoid.clear(a, b, edge_bound);
      // Near an end: pieces of at most kConePiece, each tested at the least bound on it.
      const double length = (b - a).norm();
      const int pieces = std::max(1, static_cast<int>(std::ceil(length / kConePiece)));
      for (int k = 0; k < pieces; ++k) {
        const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(k) / pieces);
        const Eigen::Vector2d q = a + (b - a) * (static_cast<double>(k + 1) / pieces);
        const double piece_bound =
            std::min({edge_bound, start_clearance + pointSegmentDistance(start, p, q),
                      goal_clearance + pointSegmentDistance(goal, p, q)});
        if (!m.site_index.segmentIsClear(p, q, piece_bound) || !avoid.clear(p, q, piece_bound))
          return false;
      }
      return true;
    };
  };
  const auto visible = visibleWith(edge_bound);

  // In sight of each other: the straight segment is the shortest path there is. (The graph
  // route can wind round a small obstacle beside the two, e.g. a post in an open room, and the
  // taut path keeps the route's side of it.)
  if (m.config.shortcut && visible(start, goal)) {
    r.path = r.path_unshortcut = {start, goal};
    r.length = r.length_unshortcut = (goal - start).norm();
    r.min_clearance = std::min(m.pathClearance(r.path), pathDistance(r.path, avoid.points));
    r.status = PlanStatus::kOk;
    r.total_ms = msSince(t_begin);
    return r;
  }

  // Join start and goal to the graph through virtual nodes: S = n, G = n + 1, then the split
  // points on the edges they reach.
  auto t0 = Clock::now();
  const Impl::Joins start_joins = m.connect(start, avoid);
  const Impl::Joins goal_joins = m.connect(goal, avoid);
  r.connect_ms = msSince(t0);
  if (start_joins.links.empty() || goal_joins.links.empty()) {
    // Where an end reaches no graph edge (an open region whose medial axis is pruned, or a
    // cap on the join): the taut path through the triangles between them, at the graph's own
    // clearance, else the precise reason.
    t0 = Clock::now();
    const auto portals = m.region.channel(m.mesh, m.sites, start, goal);
    const double channel_bound = m.config.edgeClearance() - 1e-9;
    if (portals) {
      if (auto path =
              m.funnelThrough(*portals, start, goal, channel_bound, visibleWith(channel_bound))) {
        r.path = r.path_unshortcut = *std::move(path);
        r.length = r.length_unshortcut = pathLength(r.path);
        r.min_clearance = std::min(m.pathClearance(r.path), pathDistance(r.path, avoid.points));
        r.shortcut_ms = msSince(t0);
        r.status = PlanStatus::kOk;
        r.total_ms = msSince(t_begin);
        return r;
      }
    }
    const std::string channel =
        portals ? fmt(", and the funnel through the %.0f triangles between start and goal "
                      "does not keep clearance >= %.3f m",
                      static_cast<double>(portals->size() + 1), m.config.edgeClearance())
                : std::string(
                      ", and no chain of triangles with gaps >= 2 x robot_radius joins "
                      "start and goal");
    const bool start_failed = start_joins.links.empty();
    const Impl::Joins& j = start_failed ? start_joins : goal_joins;
    const Eigen::Vector2d& p = start_failed ? start : goal;
    std::string why =
        fmt(" (%.3f, %.3f) reaches no graph edge by a straight segment with "
            "clearance >= %.3f m",
            p.x(), p.y(), radius);
    if (m.config.max_connection_distance > 0.0)
      why += fmt(" within max_connection_distance %.2f m", m.config.max_connection_distance);
    why += j.located
               ? fmt(": %.0f edges of its free region tried, %.0f blocked", j.tried, j.blocked)
               : fmt(": it lies outside the triangulation; %.0f nearest edges tried, %.0f "
                     "blocked",
                     j.tried, j.blocked);
    return fail(start_failed ? PlanStatus::kStartNotConnectable : PlanStatus::kGoalNotConnectable,
                std::string(start_failed ? "start" : "goal") + why + channel);
  }
  const auto& start_links = start_joins.links;
  const auto& goal_links = goal_joins.links;

  // A* on the contracted graph (chain_graph.hpp). Virtual nodes: S = n, G = n + 1, then one
  // split point per join; a split point on chain c at arc length s links to c's two ends (s and
  // length - s away), and start and goal split points on one chain link to each other.
  t0 = Clock::now();
  const PlannerGraph& cg = m.chains.graph();
  const auto& chains = m.chains.chains();
  const auto& gv = m.graph.vertices();
  const auto& ge = m.graph.edges();
  const int n = static_cast<int>(cg.vertexCount());
  std::vector<Eigen::Vector2d> positions{start, goal};
  std::vector<VirtualEdge> extra;
  struct Split {
    int node, chain, index;  ///< virtual node id; chain; index of the split edge in the chain
    double arc;              ///< arc length along the chain from its first vertex
  };
  struct Meta {
    enum Kind { kEnd, kToFirst, kToLast, kAlong } kind;
    int split = 0, other = 0;  ///< indices into splits
  };
  std::vector<Split> splits;
  std::vector<Meta> meta;
  const auto addExtra = [&](int u, int v, double length, Meta info) {
    extra.push_back({u, v, length});
    meta.push_back(info);
  };
  std::vector<int> start_splits, goal_splits;
  const auto link = [&](int end_node, const Impl::Connection& c, std::vector<int>& list) {
    const int chain = m.chains.chainOf(c.edge), index = m.chains.indexInChain(c.edge);
    const auto& ch = chains[chain];
    const double arc = ch.prefix[index] + (c.point - gv[ch.vertices[index]]).norm();
    const int node = n + static_cast<int>(positions.size());
    positions.push_back(c.point);
    const int id = static_cast<int>(splits.size());
    splits.push_back({node, chain, index, arc});
    list.push_back(id);
    addExtra(end_node, node, (positions[end_node - n] - c.point).norm(), {Meta::kEnd, id, 0});
    // Along the chain to either end, unless a live obstacle blocks an edge on the way.
    const int last = static_cast<int>(ch.edges.size());
    if (avoid.empty() || !avoid.blockedBetween(chain, -1, index))
      addExtra(node, ch.a, arc, {Meta::kToFirst, id, 0});
    if (avoid.empty() || !avoid.blockedBetween(chain, index, last))
      addExtra(node, ch.b, std::max(0.0, ch.length() - arc), {Meta::kToLast, id, 0});
  };
  for (const auto& c : start_links) link(n, c, start_splits);
  for (const auto& c : goal_links) link(n + 1, c, goal_splits);
  for (int i : start_splits)
    for (int j : goal_splits)
      if (splits[i].chain == splits[j].chain &&
          (avoid.empty() ||
           !avoid.blockedBetween(splits[i].chain, std::min(splits[i].index, splits[j].index),
                                 std::max(splits[i].index, splits[j].index))))
        addExtra(splits[i].node, splits[j].node, std::abs(splits[i].arc - splits[j].arc),
                 {Meta::kAlong, i, j});
  // Chains with a blocked edge are out of this search (an infinite length).
  std::vector<double> scale;
  if (!avoid.empty()) {
    scale.assign(cg.edgeCount(), 1.0);
    for (std::size_t k = 0; k < cg.edgeCount(); ++k)
      if (avoid.blocked.count(m.chains.chainOfGraphEdge(static_cast<int>(k))))
        scale[k] = std::numeric_limits<double>::infinity();
  }
  const GraphPath found = aStar(cg, n, n + 1, extra, positions, scale);
  r.astar_ms = msSince(t0);
  if (!found.found)
    return fail(PlanStatus::kNoPath,
                fmt("no path: start (%.3f, %.3f) and goal (%.3f, %.3f) are on parts of the "
                    "Voronoi graph that do not meet at this clearance",
                    start.x(), start.y(), goal.x(), goal.y()));

  // Expand a route back into Voronoi vertices. Whole Voronoi edges bring their exact clearance;
  // the pieces to and from split points are measured, bounded by the running minimum.
  t0 = Clock::now();
  const auto expand = [&](const GraphPath& found, std::vector<Eigen::Vector2d>& out) {
    double unshortcut_clearance =
        std::min(m.site_index.nearestDistance(start), m.site_index.nearestDistance(goal));
    out.clear();
    out.push_back(start);
    const auto append = [&](const Eigen::Vector2d& p, int full_edge) {
      unshortcut_clearance =
          full_edge >= 0 ? std::min(unshortcut_clearance, ge[full_edge].clearance)
                         : m.site_index.segmentClearance(out.back(), p, unshortcut_clearance);
      out.push_back(p);
    };
    // Chain vertices from index `from` to index `to` (either direction).
    const auto walkChain = [&](const ChainGraph::Chain& ch, int from, int to) {
      const int step = to >= from ? 1 : -1;
      for (int i = from;; i += step) {
        const bool first = i == from;
        const int edge = step > 0 ? (i > 0 ? ch.edges[i - 1] : -1) : ch.edges[i];
        // The first step starts at the path's current end: a split point (partial edge) or, when
        // walking on from a junction, measured anyway (cheap, and exact either way).
        append(gv[ch.vertices[i]], first ? -1 : edge);
        if (i == to) break;
      }
    };
    for (std::size_t k = 0; k < found.edges.size(); ++k) {
      const int from = found.vertices[k], to = found.vertices[k + 1], e = found.edges[k];
      if (e >= 0) {  // a whole chain
        const auto& ch = chains[m.chains.chainOfGraphEdge(e)];
        const int last = static_cast<int>(ch.vertices.size()) - 1;
        if (from == ch.a)
          for (int i = 1; i <= last; ++i) append(gv[ch.vertices[i]], ch.edges[i - 1]);
        else
          for (int i = last - 1; i >= 0; --i) append(gv[ch.vertices[i]], ch.edges[i]);
        continue;
      }
      const Meta& info = meta[-1 - e];
      const Split& sp = splits[info.split];
      const auto& ch = chains[sp.chain];
      const int last = static_cast<int>(ch.vertices.size()) - 1;
      switch (info.kind) {
        case Meta::kEnd:
          append(positions[to - n], -1);
          break;
        case Meta::kToFirst:  // split point <-> vertices[0]: edges index .. 0
          if (from == sp.node)
            walkChain(ch, sp.index, 0);
          else {
            if (sp.index >= 1) walkChain(ch, 1, sp.index);
            append(positions[sp.node - n], -1);
          }
          break;
        case Meta::kToLast:  // split point <-> vertices[last]
          if (from == sp.node)
            walkChain(ch, sp.index + 1, last);
          else {
            if (last - 1 >= sp.index + 1) walkChain(ch, last - 1, sp.index + 1);
            append(positions[sp.node - n], -1);
          }
          break;
        case Meta::kAlong: {  // start split -> goal split on one chain
          const Split& sg = splits[info.other];
          if (sp.arc <= sg.arc) {
            if (sg.index > sp.index) walkChain(ch, sp.index + 1, sg.index);
          } else if (sp.index > sg.index) {
            walkChain(ch, sp.index, sg.index + 1);
          }
          append(positions[sg.node - n], -1);
          break;
        }
      }
    }
    // Drop repeated points (a split at a vertex, start on the graph).
    std::size_t kept = 0;
    for (std::size_t i = 0; i < out.size(); ++i)
      if (kept == 0 || (out[i] - out[kept - 1]).norm() > 1e-9) out[kept++] = out[i];
    out.resize(kept);
    if (out.size() == 1) out.push_back(goal);  // start == goal
    return unshortcut_clearance;
  };
  const double unshortcut_clearance = expand(found, r.path_unshortcut);
  r.length_unshortcut = pathLength(r.path_unshortcut);
  if (m.config.shortcut) {
    const auto shorten = [&](const std::vector<Eigen::Vector2d>& graph_path) {
      if (auto taut = m.funnelShortcut(graph_path, start, goal, edge_bound, visible))
        return *std::move(taut);
      // Where the funnel fails: greedy shortcut of the densified graph path, then string
      // pulling round the inside of the bends. (Greedy from both ends and keeping the shorter
      // gained < 1 % on top of the pulling for ~15 % more time; bench/RESULTS.md.)
      return pullTaut(shortcutPath(densifyPath(graph_path, m.config.shortcut_step), visible),
                      visible, m.config.shortcut_pull_sweeps);
    };
    r.path = shorten(r.path_unshortcut);
    r.length = pathLength(r.path);
    // The graph's shortest route is not always the one whose taut path is shortest: a route
    // along the medial axis of open space is long on the graph and short when pulled (a block
    // passed on its far side). Alternative routes: A* again with the edges of the routes found
    // so far made longer, each shortcut too; the shortest taut path wins.
    std::vector<std::vector<int>> routes{found.edges};
    for (int alt = 0; alt < m.config.shortcut_alternatives; ++alt) {
      if (scale.empty()) scale.assign(cg.edgeCount(), 1.0);
      for (int e : routes.back())
        if (e >= 0 && std::isfinite(scale[e])) scale[e] = m.config.alternative_penalty;
      const GraphPath other = aStar(cg, n, n + 1, extra, positions, scale);
      if (!other.found || std::find(routes.begin(), routes.end(), other.edges) != routes.end())
        break;
      routes.push_back(other.edges);
      std::vector<Eigen::Vector2d> other_graph_path;
      expand(other, other_graph_path);
      std::vector<Eigen::Vector2d> other_path = shorten(other_graph_path);
      const double other_length = pathLength(other_path);
      if (other_length < r.length - 1e-9) {
        r.path = std::move(other_path);
        r.length = other_length;
        r.path_unshortcut = std::move(other_graph_path);
        r.length_unshortcut = pathLength(r.path_unshortcut);
      }
    }
    r.min_clearance = m.pathClearance(r.path);
  } else {
    r.path = r.path_unshortcut;
    r.min_clearance = unshortcut_clearance;
  }
  r.length = pathLength(r.path);
  if (!avoid.empty())
    r.min_clearance = std::min(r.min_clearance, pathDistance(r.path, avoid.points));
  r.shortcut_ms = msSince(t0);
  r.status = PlanStatus::kOk;
  r.total_ms = msSince(t_begin);
  return r;
}

}  // namespace sparse_nav::core
