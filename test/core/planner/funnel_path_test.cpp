// The funnel shortcut: portals of a route's channel through the Delaunay triangulation, the
// funnel algorithm on hand-made portals, and the planner's taut paths and alternative routes.
// Covers core/planner/funnel_path and triangle_mesh.
#include "core/planner/funnel_path.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/planner/path_shortcut.hpp"
#include "planner_fixtures.hpp"
#include "sparse_nav/core/planner/voronoi_diagram.hpp"
#include "sparse_nav/core/planner/voronoi_planner.hpp"

namespace sparse_nav::core {
namespace {

using test::addBox;

TEST(FunnelPath, StraightWhenEveryPortalAdmitsTheLine) {
  const std::vector<PortalPoints> portals = {
      {{1.0, 1.0}, {1.0, -1.0}}, {{2.0, 0.5}, {2.0, -0.2}}, {{3.0, 2.0}, {3.0, -0.1}}};
  const auto path = funnelPath({0.0, 0.0}, {4.0, 0.0}, portals);
  ASSERT_EQ(path.size(), 2u);
  EXPECT_NEAR(pathLength(path), 4.0, 1e-12);
}

TEST(FunnelPath, BendsAtTheEndOfAWindowOnEitherSide) {
  // Travel in +x: "left" is +y. A window above the straight line: the path bends at its right
  // (lower) end; mirrored, at its left (upper) end.
  std::vector<FunnelCorner> corners;
  const auto up = funnelPath({0.0, 0.0}, {2.0, 0.0}, {{{1.0, 1.0}, {1.0, 0.5}}}, &corners);
  ASSERT_EQ(up.size(), 3u);
  EXPECT_NEAR((up[1] - Eigen::Vector2d(1.0, 0.5)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(pathLength(up), 2.0 * std::hypot(1.0, 0.5), 1e-12);
  ASSERT_EQ(corners.size(), 1u);
  EXPECT_EQ(corners[0].portal, 0);
  EXPECT_FALSE(corners[0].left);

  const auto down = funnelPath({0.0, 0.0}, {2.0, 0.0}, {{{1.0, -0.5}, {1.0, -1.0}}}, &corners);
  ASSERT_EQ(down.size(), 3u);
  EXPECT_NEAR((down[1] - Eigen::Vector2d(1.0, -0.5)).norm(), 0.0, 1e-12);
  ASSERT_EQ(corners.size(), 1u);
  EXPECT_TRUE(corners[0].left);
}

TEST(FunnelPath, ZigZagThroughAlternatingWindows) {
  // Windows alternately high and low: the path touches the inner end of each one whose line of
  // sight is blocked. Portals at x = 1 (y in [1, 2]), x = 2 (y in [-2, -1]), x = 3 (y in [1, 2]).
  const std::vector<PortalPoints> portals = {
      {{1.0, 2.0}, {1.0, 1.0}}, {{2.0, -1.0}, {2.0, -2.0}}, {{3.0, 2.0}, {3.0, 1.0}}};
  const auto path = funnelPath({0.0, 0.0}, {4.0, 0.0}, portals);
  const std::vector<Eigen::Vector2d> expected = {
      {0.0, 0.0}, {1.0, 1.0}, {2.0, -1.0}, {3.0, 1.0}, {4.0, 0.0}};
  ASSERT_EQ(path.size(), expected.size());
  for (std::size_t i = 0; i < path.size(); ++i)
    EXPECT_NEAR((path[i] - expected[i]).norm(), 0.0, 1e-12) << i;
}

TEST(FunnelPath, ShrinkKeepsTheBoundAndCollapsesNarrowDoors) {
  const std::vector<Eigen::Vector2d> sites = {{0.0, 0.0}, {0.0, 2.0}, {1.0, 0.0}, {1.0, 0.4}};
  const auto gates = shrinkPortals({{1, 0}, {3, 2}}, sites, 0.3);
  ASSERT_EQ(gates.size(), 2u);
  EXPECT_NEAR((gates[0].left - Eigen::Vector2d(0.0, 1.7)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((gates[0].right - Eigen::Vector2d(0.0, 0.3)).norm(), 0.0, 1e-12);
  // 0.4 m wide < 2 * 0.3: its midpoint.
  EXPECT_NEAR((gates[1].left - Eigen::Vector2d(1.0, 0.2)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((gates[1].right - gates[1].left).norm(), 0.0, 1e-12);
}

/// Sites on a jittery lattice (every cell of a 6 x 6 grid, 1 m apart, moved a little).
std::vector<Eigen::Vector2d> lattice() {
  std::vector<Eigen::Vector2d> sites;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      sites.emplace_back(i + 0.05 * std::sin(7.0 * i + 3.0 * j), j + 0.05 * std::cos(5.0 * i + j));
  return sites;
}

TEST(TriangleMesh, LocateFindsTheContainingTriangleOrNone) {
  const VoronoiDiagram d = computeVoronoiDiagram(lattice());
  const TriangleMesh& mesh = d.mesh;
  ASSERT_FALSE(mesh.empty());
  EXPECT_EQ(mesh.corners.size(), mesh.neighbours.size());
  for (const Eigen::Vector2d& p :
       {Eigen::Vector2d(2.3, 2.7), Eigen::Vector2d(0.4, 4.6), Eigen::Vector2d(4.9, 0.2)}) {
    const int t = mesh.locate(d.sites, p, static_cast<int>(mesh.corners.size()) - 1);
    ASSERT_GE(t, 0);
    const auto& c = mesh.corners[t];
    for (int i = 0; i < 3; ++i)
      EXPECT_GE(orientation(d.sites[c[(i + 1) % 3]], d.sites[c[(i + 2) % 3]], p), 0.0);
  }
  EXPECT_EQ(mesh.locate(d.sites, {-3.0, 2.0}), -1);
  EXPECT_EQ(mesh.locate(d.sites, {std::nan(""), 2.0}), -1);
}

TEST(ChannelPortals, CrossedEdgesStraddleThePathAndBacktrackingCancels) {
  const VoronoiDiagram d = computeVoronoiDiagram(lattice());
  const std::vector<Eigen::Vector2d> line = {{0.5, 0.5}, {4.5, 3.5}};
  const auto portals = channelPortals(d.mesh, d.sites, line);
  ASSERT_TRUE(portals.has_value());
  ASSERT_GE(portals->size(), 4u);  // at least one lattice column crossed per metre in x
  for (const Portal& p : *portals) {
    // The left site is left of the travel direction, the right one right of it.
    EXPECT_GT(orientation(line[0], line[1], d.sites[p.left]), 0.0);
    EXPECT_LT(orientation(line[0], line[1], d.sites[p.right]), 0.0);
  }
  // There and back again: nothing is crossed in the end.
  const auto back = channelPortals(d.mesh, d.sites, {line[0], line[1], line[0]});
  ASSERT_TRUE(back.has_value());
  EXPECT_TRUE(back->empty());
  // Leaving the hull is no channel.
  EXPECT_FALSE(channelPortals(d.mesh, d.sites, {{0.5, 0.5}, {9.0, 0.5}}).has_value());
}

double bruteClearance(const std::vector<Eigen::Vector2d>& sites,
                      const std::vector<Eigen::Vector2d>& path) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < path.size(); ++i)
    for (const auto& s : sites)
      best = std::min(best, pointSegmentDistance(s, path[i - 1], path[i]));
  return best;
}

/// Length of the taut path from s round the disc (c, r) to g, wrapping it on the side that turns
/// `clockwise` from the direction c -> s to c -> g: the two tangents plus the arc between them.
double wrapped(const Eigen::Vector2d& s, const Eigen::Vector2d& c, const Eigen::Vector2d& g,
               double r, bool clockwise) {
  const double ds = (s - c).norm(), dg = (g - c).norm();
  const double from = std::atan2(s.y() - c.y(), s.x() - c.x());
  const double to = std::atan2(g.y() - c.y(), g.x() - c.x());
  double sweep = clockwise ? from - to : to - from;
  while (sweep < 0.0) sweep += 2.0 * M_PI;
  const double arc = sweep - std::acos(r / ds) - std::acos(r / dg);
  return std::sqrt(ds * ds - r * r) + std::sqrt(dg * dg - r * r) + r * std::max(0.0, arc);
}

/// A 10 x 10 room with a 6 x 2 bar at [2, 8] x [2, 4]: wide open above it (the medial axis at
/// y ~ 7), a 2 m corridor below it (axis at y = 1).
std::vector<Eigen::Vector2d> barRoom() {
  std::vector<Eigen::Vector2d> sites;
  addBox(sites, 0.0, 0.0, 10.0, 10.0);
  addBox(sites, 2.0, 2.0, 8.0, 4.0);
  return sites;
}

TEST(VoronoiPlanner, AlternativeRouteWinsWhenItsTautPathIsShorter) {
  // From (1, 2.5), level with the bar's lower half, to (9, 4.5), above its top. Taut over the
  // top: ~1.8 m up to the corner, 6 m along, ~1 m down: ~8.9 m; under it ~10.2 m. On the graph
  // the top route is the longer one (it rises to the open space's medial axis, y ~ 7), so A*
  // picks the bottom; only the alternative finds the top.
  const Eigen::Vector2d start(1.0, 2.5), goal(9.0, 4.5);
  VoronoiPlannerConfig c;
  c.robot_radius = 0.25;
  c.shortcut_alternatives = 0;
  const VoronoiPlanner single(barRoom(), c);
  const PlanResult below = single.plan(start, goal);
  ASSERT_TRUE(below.ok()) << below.reason;
  const auto lowest = [](const std::vector<Eigen::Vector2d>& p) {
    double y = std::numeric_limits<double>::infinity();
    for (const auto& q : p) y = std::min(y, q.y());
    return y;
  };
  EXPECT_LT(lowest(below.path), 2.0) << "the graph's shortest route passes under the bar";

  c.shortcut_alternatives = 1;
  const VoronoiPlanner planner(barRoom(), c);
  const PlanResult r = planner.plan(start, goal);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_GT(lowest(r.path), 2.2) << "the alternative over the bar should win";
  EXPECT_LT(r.length, below.length - 1.0);
  // Optimal: the line to the goal clears the corner (8, 4), so the taut path wraps the corner
  // (2, 4) only, clockwise (from its left over its top). The funnel's bound is the radius
  // + 5 mm.
  const Eigen::Vector2d corner(2.0, 4.0);
  EXPECT_GT(r.length, wrapped(start, corner, goal, 0.25, true) - 1e-6);
  EXPECT_LT(r.length, wrapped(start, corner, goal, 0.255, true) + 0.01);
  EXPECT_GE(bruteClearance(planner.sites(), r.path), 0.25 - 1e-9);
  EXPECT_NEAR(r.min_clearance, bruteClearance(planner.sites(), r.path), 1e-9);
}

TEST(VoronoiPlanner, FunnelPathIsTautRoundACorner) {
  // From below-left of the bar to its right side: the taut path hugs the bar's lower-right
  // corner at the bound.
  VoronoiPlannerConfig c;
  c.robot_radius = 0.25;
  const VoronoiPlanner planner(barRoom(), c);
  const Eigen::Vector2d start(1.0, 1.0), goal(9.0, 3.0);
  const PlanResult r = planner.plan(start, goal);
  ASSERT_TRUE(r.ok()) << r.reason;
  // The straight line is blocked by the bar; the taut path wraps its corner (8, 2)
  // counter-clockwise (under it and up its right side).
  const Eigen::Vector2d corner(8.0, 2.0);
  EXPECT_GT(r.length, wrapped(start, corner, goal, 0.25, false) - 1e-6);
  EXPECT_LT(r.length, wrapped(start, corner, goal, 0.255, false) + 0.01);
  EXPECT_LT(r.length, r.length_unshortcut);
  EXPECT_GE(bruteClearance(planner.sites(), r.path), 0.25 - 1e-9);
}

TEST(VoronoiPlannerConfig, AlternativeParametersAreValidated) {
  VoronoiPlannerConfig c;
  c.shortcut_alternatives = -1;
  EXPECT_NE(c.validate().find("shortcut_alternatives"), std::string::npos);
  c = VoronoiPlannerConfig();
  c.alternative_penalty = 0.5;
  EXPECT_NE(c.validate().find("alternative_penalty"), std::string::npos);
}

}  // namespace
}  // namespace sparse_nav::core
