// Taut paths for a query: the segment test with its clearance cone near the ends, and the funnel
// through the Delaunay channel of a route, repaired where a corner comes too close to a site.
#include <algorithm>
#include <cmath>

#include "core/planner/planner_impl.hpp"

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

}  // namespace

SegmentTest VoronoiPlanner::Impl::visibility(const Eigen::Vector2d& start,
                                             const Eigen::Vector2d& goal, const LiveAvoid& avoid,
                                             double edge_bound) const {
  // Keep the bound the graph path meets: edge_bound everywhere, except that where start or goal
  // stand closer to a wall than that, the path may leave them at their clearance and must gain
  // clearance as fast as it moves away (a cone: bound = clearance at the end + distance from
  // it). A single global "min of the two" bound would let string pulling hug every wall of the
  // route at the start's clearance.
  const double start_clearance = site_index.nearestDistance(start) - 1e-9;
  const double goal_clearance = site_index.nearestDistance(goal) - 1e-9;
  return [this, &avoid, start, goal, start_clearance, goal_clearance, edge_bound](
             const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    if (!freeAlong(a, b)) return false;
    // Lowest bound on a-b: at its point nearest to start or goal (bound varies by <= length).
    const double lo = std::min({edge_bound, start_clearance + pointSegmentDistance(start, a, b),
                                goal_clearance + pointSegmentDistance(goal, a, b)});
    if (lo >= edge_bound)
      return site_index.segmentIsClear(a, b, edge_bound) && avoid.clear(a, b, edge_bound);
    // Near an end: pieces of at most kConePiece, each tested at the least bound on it.
    const double length = (b - a).norm();
    const int pieces = std::max(1, static_cast<int>(std::ceil(length / kConePiece)));
    for (int k = 0; k < pieces; ++k) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(k) / pieces);
      const Eigen::Vector2d q = a + (b - a) * (static_cast<double>(k + 1) / pieces);
      const double piece_bound =
          std::min({edge_bound, start_clearance + pointSegmentDistance(start, p, q),
                    goal_clearance + pointSegmentDistance(goal, p, q)});
      if (!site_index.segmentIsClear(p, q, piece_bound) || !avoid.clear(p, q, piece_bound))
        return false;
    }
    return true;
  };
}

std::optional<std::vector<Eigen::Vector2d>> VoronoiPlanner::Impl::funnelShortcut(
    const std::vector<Eigen::Vector2d>& graph_path, const Eigen::Vector2d& start,
    const Eigen::Vector2d& goal, double edge_bound, const SegmentTest& visible) const {
  const auto portals = channelPortals(mesh, sites, graph_path);
  if (!portals) return std::nullopt;
  return funnelThrough(*portals, start, goal, edge_bound, visible);
}

std::optional<std::vector<Eigen::Vector2d>> VoronoiPlanner::Impl::funnelThrough(
    const std::vector<Portal>& portals, const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
    double edge_bound, const SegmentTest& visible) const {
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

bool VoronoiPlanner::Impl::repairSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                         double edge_bound, const SegmentTest& visible, int depth,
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

double VoronoiPlanner::Impl::pathClearance(const std::vector<Eigen::Vector2d>& path) const {
  if (path.empty()) return 0.0;
  double best = site_index.nearestDistance(path.front());
  for (std::size_t i = 1; i < path.size(); ++i)
    best = site_index.segmentClearance(path[i - 1], path[i], best);
  return best;
}

}  // namespace sparse_nav::core
