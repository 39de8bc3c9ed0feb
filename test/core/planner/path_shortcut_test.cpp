// Shortcutting and string pulling (core/planner/path_shortcut.hpp) against analytic answers and
// brute force: every segment of the result is visible, the length never grows, and around a disc
// the pulled path approaches the taut (tangent-arc) length.
#include "core/planner/path_shortcut.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sparse_nav/core/planner/voronoi_diagram.hpp"

namespace sparse_nav::core {
namespace {

/// Visible = the segment keeps at least `r` from the point `o` (a disc obstacle).
SegmentTest discTest(const Eigen::Vector2d& o, double r) {
  return [o, r](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return pointSegmentDistance(o, a, b) >= r;
  };
}

void expectAllVisible(const std::vector<Eigen::Vector2d>& path, const SegmentTest& visible) {
  for (std::size_t i = 1; i < path.size(); ++i)
    EXPECT_TRUE(visible(path[i - 1], path[i])) << "segment " << i;
}

TEST(PathShortcut, DensifySplitsOnlyLongSegments) {
  const std::vector<Eigen::Vector2d> path = {{0, 0}, {1, 0}, {1, 0.1}};
  const auto dense = densifyPath(path, 0.3);
  ASSERT_EQ(dense.size(), 6u);  // 1 m -> 4 pieces of 0.25 m, 0.1 m stays
  EXPECT_NEAR(pathLength(dense), pathLength(path), 1e-12);
  for (std::size_t i = 1; i < dense.size(); ++i)
    EXPECT_LE((dense[i] - dense[i - 1]).norm(), 0.3 + 1e-12);
  EXPECT_EQ(dense.front(), path.front());
  EXPECT_EQ(dense.back(), path.back());
}

TEST(PathShortcut, PullTautAroundADiscApproachesTheTangentPath) {
  // From (-2, 0) to (2, 0) around a disc of radius 1 at the origin, starting from a wide detour
  // over (0, 3). The shortest path: two tangents of length sqrt(3) and an arc of pi / 3,
  // 2 sqrt(3) + pi / 3 = 4.511; polygonal paths outside the disc are longer.
  const Eigen::Vector2d o(0.0, 0.0);
  const auto visible = discTest(o, 1.0);
  std::vector<Eigen::Vector2d> path = {{-2, 0}, {-2, 3}, {2, 3}, {2, 0}};
  expectAllVisible(path, visible);
  const double taut = 2.0 * std::sqrt(3.0) + M_PI / 3.0;
  const auto shortcut = shortcutPath(densifyPath(path, 0.2), visible);
  const auto pulled = pullTaut(shortcut, visible, 6);
  expectAllVisible(pulled, visible);
  EXPECT_LE(pathLength(pulled), pathLength(shortcut) + 1e-12);
  EXPECT_GE(pathLength(pulled), taut - 1e-9);
  EXPECT_LT(pathLength(pulled), taut * 1.03);  // the shortcut alone: over (+-1.x, 3)
  EXPECT_GT(pathLength(shortcut), taut * 1.1);
  EXPECT_EQ(pulled.front(), path.front());
  EXPECT_EQ(pulled.back(), path.back());
}

TEST(PathShortcut, PullTautKeepsEverySegmentVisibleAmongRandomDiscs) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector2d> discs;
    for (int k = 0; k < 15; ++k) discs.emplace_back(u(rng), u(rng));
    const double r = 0.4;
    const SegmentTest visible = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      for (const auto& d : discs)
        if (pointSegmentDistance(d, a, b) < r) return false;
      return true;
    };
    // A random walk of short visible steps as the "graph path".
    std::vector<Eigen::Vector2d> path{{u(rng), u(rng)}};
    bool ok = true;
    for (const auto& d : discs) ok = ok && (d - path[0]).norm() >= r;
    if (!ok) continue;
    std::normal_distribution<double> step(0.0, 0.3);
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector2d next = path.back() + Eigen::Vector2d(step(rng), step(rng));
      if (visible(path.back(), next)) path.push_back(next);
    }
    if (path.size() < 3) continue;
    const auto pulled = pullTaut(shortcutPath(path, visible), visible, 3);
    expectAllVisible(pulled, visible);
    EXPECT_LE(pathLength(pulled), pathLength(path) + 1e-9);
    EXPECT_EQ(pulled.front(), path.front());
    EXPECT_EQ(pulled.back(), path.back());
  }
}

}  // namespace
}  // namespace sparse_nav::core
