// The tiled score pyramid (score_pyramid.cpp) gives, cell for cell, the values of the dense
// definition: level h = max of the base over the 2^h x 2^h cells starting there (inside the
// window), allowed = within r cells (a square) of a cell whose centre was observed free.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "sparse_nav/core/slam/free_space_grid.hpp"
#include "sparse_nav/core/slam/nearest_point_field.hpp"
#include "sparse_nav/core/slam/relocalizer.hpp"

namespace sparse_nav::core {
namespace {

using Vec = Eigen::Vector2d;

/// Points in two clusters far apart (tiles with a gap between), on both sides of 0.
struct Scene {
  std::vector<Vec> points;
  NearestPointField field;
  FreeSpaceGrid free;
  Scene() {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-4.0, 4.0);
    for (const Vec& c : {Vec(-3.0, -2.0), Vec(25.0, 9.0)})
      for (int i = 0; i < 150; ++i) {
        points.push_back(c + Vec(u(rng), u(rng)));
        field.addPoint(points.back(), static_cast<std::int32_t>(points.size() - 1),
                       [this](std::int32_t j) { return points[static_cast<std::size_t>(j)]; });
      }
    std::vector<Vec> ends;
    for (int k = 0; k < 90; ++k)
      ends.push_back(Vec(-3.0, -2.0) + 3.0 * Vec(std::cos(k * 0.07), std::sin(k * 0.07)));
    free.addScan(Vec(-3.0, -2.0), ends);
  }
};

int bruteLevel(const TiledGrid<std::uint8_t>& base, const ScorePyramid& p, int h, int x, int y) {
  int m = 0;
  for (int v = y; v < std::min(y + (1 << h), p.height()); ++v)
    for (int u = x; u < std::min(x + (1 << h), p.width()); ++u)
      m = std::max(m, static_cast<int>(base.atGlobal(u + p.minX(), v + p.minY())));
  return m;
}

TEST(ScorePyramid, EveryLevelIsTheBlockMaximumOfTheBase) {
  const Scene s;
  const auto& base = s.field.coarseScores();
  const ScorePyramid p(base, 6);
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p.minX(), base.minX() - 64);
  EXPECT_EQ(p.width(), base.width() + 64);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> ux(-3, p.width() + 3), uy(-3, p.height() + 3);
  int nonzero = 0;
  for (int k = 0; k < 4000; ++k) {
    const int x = ux(rng), y = uy(rng), h = k % 7;
    const int want =
        (x < 0 || y < 0 || x >= p.width() || y >= p.height()) ? 0 : bruteLevel(base, p, h, x, y);
    ASSERT_EQ(p.at(h, x, y), want) << h << " " << x << " " << y;
    nonzero += want > 0;
  }
  EXPECT_GT(nonzero, 100);  // the test looked at content, not only at empty space
  // Tiled: far fewer bytes than 7 dense levels over the window.
  EXPECT_LT(p.memoryBytes(), 7u * static_cast<std::size_t>(p.width()) * p.height() / 2);
}

TEST(ScorePyramid, AllowedIsTheSquareGrowthOfTheObservedFreeCells) {
  const Scene s;
  const ScorePyramid p(s.field.coarseScores(), 6, s.free, 0.5);
  ASSERT_TRUE(p.hasAllowed());
  const int r = static_cast<int>(std::ceil(0.5 / p.resolution()));
  const auto freeAt = [&](int x, int y) {  // local pyramid cell, its centre observed free
    if (x < 0 || y < 0 || x >= p.width() || y >= p.height()) return false;
    return s.free.freeCount(Vec((p.minX() + x + 0.5) * p.resolution(),
                                (p.minY() + y + 0.5) * p.resolution())) > 0;
  };
  int allowed = 0;
  for (int y = 0; y < p.height(); y += 2)
    for (int x = 0; x < p.width(); x += 2) {
      bool want = false;
      for (int v = y - r; v <= y + r && !want; ++v)
        for (int u = x - r; u <= x + r && !want; ++u) want = freeAt(u, v);
      ASSERT_EQ(p.allowed(0, x, y), want) << x << " " << y;
      allowed += want;
    }
  EXPECT_GT(allowed, 50);
  EXPECT_FALSE(p.allowed(0, -1, 0));  // outside the window
  EXPECT_GT(p.allowedShare(), 0.0);
  EXPECT_LT(p.allowedShare(), 0.2);
}

}  // namespace
}  // namespace sparse_nav::core
