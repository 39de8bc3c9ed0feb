// The planning graph's parts, each against brute force: the Voronoi diagram's edges and their
// clearances (voronoi_diagram.hpp), the convex hull (convex_hull.hpp), A* on the planner graph
// (planner_graph.hpp) and its contraction into chains (chain_graph.hpp).
#include "sparse_nav/core/planner/planner_graph.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <random>

#include "core/planner/chain_graph.hpp"
#include "planner_fixtures.hpp"
#include "sparse_nav/core/planner/convex_hull.hpp"
#include "sparse_nav/core/planner/voronoi_diagram.hpp"
#include "sparse_nav/core/planner/voronoi_planner.hpp"

namespace sparse_nav::core {
namespace {

using test::addBox;
using test::addWall;
using test::clutter;
VoronoiPlannerConfig config(double radius = 0.25) { return test::plannerConfig(radius); }

TEST(VoronoiDiagram, ClearanceMinimumCanBeInteriorOrAtAnEnd) {
  const Eigen::Vector2d p(0.0, -1.0), q(0.0, 1.0);                           // bisector: the x axis
  EXPECT_NEAR(voronoiClearance({-2.0, 0.0}, {3.0, 0.0}, p, q), 1.0, 1e-12);  // crosses p-q
  EXPECT_NEAR(voronoiClearance({2.0, 0.0}, {3.0, 0.0}, p, q), std::sqrt(5.0), 1e-12);  // an end
}

TEST(VoronoiDiagram, DuplicatesAndNonFinitePointsAreDropped) {
  std::vector<Eigen::Vector2d> pts = {{0, 0}, {1, 0}, {0, 1}, {1, 1}, {0, 0}, {1, 1}};
  pts.emplace_back(std::numeric_limits<double>::quiet_NaN(), 0.0);
  const VoronoiDiagram d = computeVoronoiDiagram(pts);
  EXPECT_EQ(d.sites.size(), 4u);
  // Four cocircular points: two triangles with one circumcentre, merged into one vertex.
  EXPECT_EQ(d.vertices.size(), 1u);
  EXPECT_TRUE(d.edges.empty());
}

TEST(VoronoiDiagram, LatticeCocircularCentresAreMergedDespiteTheJitter) {
  // A 3 x 3 lattice: four unit squares, each split into two triangles with one circumcentre.
  // The jitter separates those two centres by ~1e-10 m; they must still be one vertex, and the
  // four square centres joined by the four duals of the inner lattice edges.
  std::vector<Eigen::Vector2d> pts;
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x) pts.emplace_back(0.05 * x + 12.3, 0.05 * y - 4.56);
  const VoronoiDiagram d = computeVoronoiDiagram(pts);
  ASSERT_EQ(d.vertices.size(), 4u);
  EXPECT_EQ(d.edges.size(), 4u);
  for (const auto& v : d.vertices) {
    const double fx = (v.x() - 12.3) / 0.05, fy = (v.y() + 4.56) / 0.05;
    EXPECT_NEAR(fx - std::floor(fx), 0.5, 1e-6);
    EXPECT_NEAR(fy - std::floor(fy), 0.5, 1e-6);
  }
  // The true sites are kept, not the jittered ones.
  for (const auto& s : d.sites) EXPECT_TRUE(std::find(pts.begin(), pts.end(), s) != pts.end());
}

TEST(ConvexHull, MembershipOfSitesEdgesAndOutsidePoints) {
  const auto sites = clutter(4);
  const VoronoiPlanner planner(sites, config());
  const ConvexPolygon hull(planner.hull());
  ASSERT_GE(planner.hull().size(), 4u);
  for (const auto& s : planner.sites()) EXPECT_TRUE(hull.contains(s, 1e-9));
  for (const auto& e : planner.edges()) {
    const bool inside = hull.contains(e.a) && hull.contains(e.b);
    EXPECT_EQ(inside, e.state != EdgeState::kPrunedHull);
  }
  EXPECT_FALSE(hull.contains({-0.1, 4.0}));
  EXPECT_FALSE(hull.contains({12.1, 4.0}));
  EXPECT_FALSE(hull.contains({6.0, 8.01}));
  EXPECT_TRUE(hull.contains({6.0, 4.0}));
  // Counter-clockwise.
  const auto& h = planner.hull();
  double area = 0.0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const auto& a = h[i];
    const auto& b = h[(i + 1) % h.size()];
    area += a.x() * b.y() - a.y() * b.x();
  }
  EXPECT_NEAR(area / 2.0, 96.0, 1e-9);
}

double dijkstra(const PlannerGraph& g, int s, int t) {
  std::vector<double> d(g.vertexCount(), std::numeric_limits<double>::infinity());
  using E = std::pair<double, int>;
  std::priority_queue<E, std::vector<E>, std::greater<E>> q;
  d[s] = 0.0;
  q.emplace(0.0, s);
  while (!q.empty()) {
    const auto [dv, v] = q.top();
    q.pop();
    if (dv > d[v]) continue;
    for (const auto& e : g.edges()) {
      const int u = e.u == v ? e.v : e.v == v ? e.u : -1;
      if (u >= 0 && dv + e.length < d[u]) {
        d[u] = dv + e.length;
        q.emplace(d[u], u);
      }
    }
  }
  return d[t];
}

TEST(AStar, OptimalOnThePlannerGraphAgainstDijkstra) {
  const VoronoiPlanner planner(clutter(5), config(0.2));
  const PlannerGraph& g = planner.graph();
  ASSERT_GT(g.vertexCount(), 50u);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(g.vertexCount()) - 1);
  int connected = 0;
  for (int k = 0; k < 60; ++k) {
    const int s = pick(rng), t = pick(rng);
    const double expected = dijkstra(g, s, t);
    const GraphPath p = aStar(g, s, t);
    EXPECT_EQ(p.found, std::isfinite(expected));
    EXPECT_EQ(p.found, g.component(s) == g.component(t));
    if (!p.found) continue;
    ++connected;
    EXPECT_NEAR(p.cost, expected, 1e-9);
    ASSERT_EQ(p.vertices.front(), s);
    ASSERT_EQ(p.vertices.back(), t);
    double length = 0.0;
    for (std::size_t i = 1; i < p.vertices.size(); ++i)
      length += (g.vertices()[p.vertices[i]] - g.vertices()[p.vertices[i - 1]]).norm();
    EXPECT_NEAR(length, p.cost, 1e-9);
  }
  EXPECT_GT(connected, 10);
}

TEST(ChainGraph, ContractionKeepsShortestPathsAndCoversEveryEdge) {
  const VoronoiPlanner planner(clutter(6), config(0.2));
  const PlannerGraph& full = planner.graph();
  const ChainGraph chains(full);
  EXPECT_LT(chains.graph().vertexCount(), full.vertexCount() / 2);
  // Every full edge is in exactly one chain, at the index it claims.
  std::vector<int> seen(full.edgeCount(), 0);
  for (std::size_t c = 0; c < chains.chains().size(); ++c) {
    const auto& ch = chains.chains()[c];
    ASSERT_EQ(ch.vertices.size(), ch.edges.size() + 1);
    for (std::size_t i = 0; i < ch.edges.size(); ++i) {
      ++seen[ch.edges[i]];
      EXPECT_EQ(chains.chainOf(ch.edges[i]), static_cast<int>(c));
      EXPECT_EQ(chains.indexInChain(ch.edges[i]), static_cast<int>(i));
      const auto& e = full.edges()[ch.edges[i]];
      EXPECT_TRUE((e.u == ch.vertices[i] && e.v == ch.vertices[i + 1]) ||
                  (e.v == ch.vertices[i] && e.u == ch.vertices[i + 1]));
    }
  }
  for (int count : seen) EXPECT_EQ(count, 1);
  // Junction -> full vertex, then A* on both graphs agrees.
  std::vector<int> full_vertex(chains.graph().vertexCount(), -1);
  for (const auto& ch : chains.chains()) {
    full_vertex[ch.a] = ch.vertices.front();
    full_vertex[ch.b] = ch.vertices.back();
  }
  std::mt19937 rng(8);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(full_vertex.size()) - 1);
  int compared = 0;
  for (int k = 0; k < 80; ++k) {
    const int a = pick(rng), b = pick(rng);
    const GraphPath contracted = aStar(chains.graph(), a, b);
    const GraphPath direct = aStar(full, full_vertex[a], full_vertex[b]);
    EXPECT_EQ(contracted.found, direct.found);
    if (!direct.found) continue;
    ++compared;
    EXPECT_NEAR(contracted.cost, direct.cost, 1e-9);
  }
  EXPECT_GT(compared, 10);
}

TEST(AStar, VirtualNodesAndParallelEdges) {
  // 0 -(1)- 1 -(1)- 2, plus a long parallel edge 0-2 and virtual node 3 near 2.
  const PlannerGraph g({{0, 0}, {1, 0}, {2, 0}},
                       {{0, 1, 1.0, 1.0}, {1, 2, 1.0, 1.0}, {0, 2, 5.0, 1.0}, {1, 1, 0.0, 1.0}});
  EXPECT_EQ(g.edgeCount(), 3u);  // the self-loop is dropped
  const GraphPath p = aStar(g, 0, 3, {{2, 3, 0.5}}, {{2.5, 0.0}});
  ASSERT_TRUE(p.found);
  EXPECT_NEAR(p.cost, 2.5, 1e-12);
  EXPECT_EQ(p.vertices, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(p.edges, (std::vector<int>{0, 1, -1}));  // graph edges 0, 1, then extra[0]
  EXPECT_FALSE(aStar(g, 0, 3).found);
  EXPECT_FALSE(aStar(g, 0, 9).found);
}

}  // namespace
}  // namespace sparse_nav::core
