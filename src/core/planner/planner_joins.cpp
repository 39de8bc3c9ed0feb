// The ends of a query: checks, live obstacles, and the joins onto the planning graph.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/planner/planner_impl.hpp"

namespace sparse_nav::core {
namespace {

bool finite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

/// Candidates examined after the first reachable edge (see Impl::connect).
constexpr int kExtraCandidates = 24;

}  // namespace

std::string plannerMessage(const char* format, double a, double b, double c, double d) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), format, a, b, c, d);
  return buffer;
}

bool LiveAvoid::clear(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double bound) const {
  for (const auto& q : points)
    if (pointSegmentDistance(q, a, b) < bound) return false;
  return true;
}

bool LiveAvoid::edgeBlocked(const ChainGraph& chains, int e) const {
  const auto it = blocked.find(chains.chainOf(e));
  return it != blocked.end() &&
         std::binary_search(it->second.begin(), it->second.end(), chains.indexInChain(e));
}

bool LiveAvoid::blockedBetween(int chain, int lo, int hi) const {
  const auto it = blocked.find(chain);
  if (it == blocked.end()) return false;
  const auto k = std::upper_bound(it->second.begin(), it->second.end(), lo);
  return k != it->second.end() && *k < hi;
}

bool VoronoiPlanner::Impl::freeAlong(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  if (!mask) return hull.contains(a) && hull.contains(b);
  const double length = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(length / free_step)));
  // The samples a + (b - a) i / n, interpolated in cell units (the transform is affine).
  const Eigen::Vector2d ca = mask->cellCoordinates(a), d = mask->cellCoordinates(b) - ca;
  for (int i = 0; i <= n; ++i)
    if (!mask->isFreeAtCell(ca + d * (static_cast<double>(i) / n))) return false;
  return true;
}

std::optional<PlanFailure> VoronoiPlanner::Impl::checkEnds(const Eigen::Vector2d& start,
                                                           const Eigen::Vector2d& goal) const {
  if (!finite(start) || !finite(goal))
    return PlanFailure{PlanStatus::kNonFiniteInput, "start or goal has a non-finite coordinate"};
  if (graph.edgeCount() == 0)
    return PlanFailure{
        PlanStatus::kEmptyMap,
        sites.size() < 3
            ? plannerMessage("the map has %.0f distinct points; a Voronoi graph needs 3 or more",
                             static_cast<double>(sites.size()))
            : plannerMessage("no Voronoi edge of the %.0f map points has clearance >= %.3f m "
                             "inside the hull and observed free space",
                             static_cast<double>(sites.size()), config.edgeClearance())};
  const double radius = config.robot_radius;
  const struct {
    const Eigen::Vector2d& p;
    const char* name;
    PlanStatus collision, outside;
  } ends[] = {{start, "start", PlanStatus::kStartInCollision, PlanStatus::kStartOutsideMap},
              {goal, "goal", PlanStatus::kGoalInCollision, PlanStatus::kGoalOutsideMap}};
  for (const auto& end : ends) {
    const double clearance = site_index.nearestDistance(end.p);
    if (clearance < radius)
      return PlanFailure{end.collision,
                         std::string(end.name) +
                             plannerMessage(" (%.3f, %.3f) is %.3f m from the nearest map point, "
                                            "closer than robot_radius %.3f m",
                                            end.p.x(), end.p.y(), clearance, radius)};
    if (!insideMap(end.p))
      return PlanFailure{
          end.outside,
          std::string(end.name) +
              plannerMessage(" (%.3f, %.3f) is outside the observed map", end.p.x(), end.p.y()) +
              (mask ? " (not in observed free space)" : " (outside the convex hull)")};
  }
  return std::nullopt;
}

LiveAvoid VoronoiPlanner::Impl::makeAvoid(const std::vector<Eigen::Vector2d>& points,
                                          const Eigen::Vector2d& start) const {
  LiveAvoid out;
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

double VoronoiPlanner::Impl::connectionCap() const {
  return config.max_connection_distance > 0.0 ? config.max_connection_distance
                                              : std::numeric_limits<double>::infinity();
}

GraphJoins VoronoiPlanner::Impl::connect(const Eigen::Vector2d& p, const LiveAvoid& avoid) const {
  GraphJoins out;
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

PlanFailure VoronoiPlanner::Impl::joinFailure(const Eigen::Vector2d& start,
                                              const Eigen::Vector2d& goal,
                                              const GraphJoins& start_joins,
                                              const GraphJoins& goal_joins,
                                              const std::string& channel) const {
  const bool start_failed = start_joins.links.empty();
  const GraphJoins& j = start_failed ? start_joins : goal_joins;
  const Eigen::Vector2d& p = start_failed ? start : goal;
  std::string why = plannerMessage(
      " (%.3f, %.3f) reaches no graph edge by a straight segment with clearance >= %.3f m", p.x(),
      p.y(), config.robot_radius);
  if (config.max_connection_distance > 0.0)
    why += plannerMessage(" within max_connection_distance %.2f m", config.max_connection_distance);
  why += j.located ? plannerMessage(": %.0f edges of its free region tried, %.0f blocked", j.tried,
                                    j.blocked)
                   : plannerMessage(
                         ": it lies outside the triangulation; %.0f nearest edges "
                         "tried, %.0f blocked",
                         j.tried, j.blocked);
  return {start_failed ? PlanStatus::kStartNotConnectable : PlanStatus::kGoalNotConnectable,
          std::string(start_failed ? "start" : "goal") + why + channel};
}

}  // namespace sparse_nav::core
