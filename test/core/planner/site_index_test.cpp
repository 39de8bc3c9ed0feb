// Covers core/planner/site_index and edge_index.
#include "core/planner/site_index.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "core/planner/edge_index.hpp"
#include "sparse_nav/core/planner/voronoi_diagram.hpp"

namespace sparse_nav::core {
namespace {

std::vector<Eigen::Vector2d> randomPoints(int n, unsigned seed, double extent) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-extent, extent);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(u(rng), u(rng));
  return pts;
}

TEST(SiteIndex, NearestAndSegmentQueriesMatchBruteForce) {
  const auto sites = randomPoints(400, 1, 5.0);
  for (double cell : {0.1, 0.3, 2.0}) {
    const SiteIndex index(sites, cell);
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(-9.0, 9.0);  // inside and outside the sites' box
    for (int k = 0; k < 300; ++k) {
      const Eigen::Vector2d p(u(rng), u(rng)), q(u(rng) / 3, u(rng) / 3);
      double nearest = std::numeric_limits<double>::infinity(), seg = nearest;
      for (const auto& s : sites) {
        nearest = std::min(nearest, (s - p).norm());
        seg = std::min(seg, pointSegmentDistance(s, p, q));
      }
      ASSERT_NEAR(index.nearestDistance(p), nearest, 1e-12) << "cell " << cell;
      EXPECT_NEAR(index.segmentClearance(p, q, nearest + 1.0), seg, 1e-12);
      EXPECT_NEAR(index.segmentClearance(p, q, seg * 0.5), seg * 0.5, 1e-12);  // capped
      EXPECT_EQ(index.segmentIsClear(p, q, seg * 0.999), true);
      EXPECT_EQ(index.segmentIsClear(p, q, seg * 1.001), false);
    }
  }
  EXPECT_EQ(SiteIndex().nearestDistance({0, 0}), std::numeric_limits<double>::infinity());
}

TEST(EdgeIndex, VisitsEdgesNearestFirstAndAllWithinTheRadius) {
  const auto pts = randomPoints(300, 3, 6.0);
  std::vector<PlannerGraph::Edge> edges;
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> pick(0, 299);
  for (int k = 0; k < 400; ++k) edges.push_back({pick(rng), pick(rng) % 40 + k % 260, 0.0, 1.0});
  for (auto& e : edges) e.length = (pts[e.u] - pts[e.v]).norm();
  const PlannerGraph graph(pts, edges);
  const EdgeIndex index(graph);
  std::uniform_real_distribution<double> u(-8.0, 8.0);
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector2d p(u(rng), u(rng));
    std::vector<double> expected;
    for (const auto& e : graph.edges()) {
      const double d = pointSegmentDistance(p, graph.vertices()[e.u], graph.vertices()[e.v]);
      if (d <= 2.0) expected.push_back(d);
    }
    std::sort(expected.begin(), expected.end());
    std::vector<double> got;
    index.visitByDistance(graph, p, 2.0, [&](int, double d, const Eigen::Vector2d&) {
      got.push_back(d);
      return true;
    });
    ASSERT_EQ(got.size(), expected.size());
    for (std::size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], expected[i], 1e-12);
  }
}

}  // namespace
}  // namespace sparse_nav::core
