// The tiled score pyramid (score_pyramid.cpp) gives, cell for cell, the values of the dense
// definition: level h = max of the base over the 2^h x 2^h cells starting there (inside the
// window), allowed = within r cells (a square) of a cell whose centre was observed free.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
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

/// Through the views, every level and allowed level reads 0 on the ring of cells just outside
/// the window (the tiles that cross its edge are cleared there: the views have no bound check)
/// and at() inside it.
TEST(ScorePyramid, TheRingOutsideTheWindowReadsZero) {
  const Scene s;
  // And free space across every side of the window: scans from the middle of each side.
  const ScorePyramid plain(s.field.coarseScores(), 6);
  const double res = plain.resolution();
  const Vec lo = res * Vec(plain.minX(), plain.minY());
  const Vec hi = lo + res * Vec(plain.width(), plain.height());
  FreeSpaceGrid free = s.free;
  for (const Vec& o :
       {Vec(lo.x(), 0.5 * (lo.y() + hi.y())), Vec(hi.x(), 0.5 * (lo.y() + hi.y())),
        Vec(0.5 * (lo.x() + hi.x()), lo.y()), Vec(0.5 * (lo.x() + hi.x()), hi.y())}) {
    std::vector<Vec> ends;
    for (int k = 0; k < 720; ++k)
      ends.push_back(o + 5.0 * Vec(std::cos(k * 0.0087), std::sin(k * 0.0087)));
    free.addScan(o, ends);
  }
  const ScorePyramid p(s.field.coarseScores(), 6, free, 0.5);
  ASSERT_TRUE(p.hasAllowed());
  const std::vector<ScorePyramid::View> views = p.views();
  const ScorePyramid::View allowed = p.allowedView();  // level 0; above, AllowedBlocks (below)
  // What the search reads: the views, without a bound check (at() and allowed() check it).
  const auto at = [&](int h, int x, int y) {
    return views[static_cast<std::size_t>(h)].atGlobal(x + p.minX(), y + p.minY());
  };
  const auto ok = [&](int h, int x, int y) {
    return h == 0 && allowed.atGlobal(x + p.minX(), y + p.minY()) != 0;
  };
  int checked = 0;
  for (int h = 0; h <= p.levels(); ++h)
    for (int d = 1; d <= 3; ++d) {
      for (int x = -d; x < p.width() + d; ++x)
        for (const int y : {-d, p.height() - 1 + d}) {
          ASSERT_EQ(at(h, x, y), 0) << h << " " << x << " " << y;
          ASSERT_FALSE(ok(h, x, y)) << h << " " << x << " " << y;
          ++checked;
        }
      for (int y = -d; y < p.height() + d; ++y)
        for (const int x : {-d, p.width() - 1 + d}) {
          ASSERT_EQ(at(h, x, y), 0) << h << " " << x << " " << y;
          ASSERT_FALSE(ok(h, x, y)) << h << " " << x << " " << y;
          ++checked;
        }
    }
  EXPECT_GT(checked, 1000);
  // Inside, next to the edge, the allowed pyramid does have cells (the ring test is not empty).
  int inside = 0;
  for (int h = 0; h <= p.levels(); ++h)
    for (int y = 0; y < p.height(); ++y)
      for (int x = 0; x < p.width(); ++x) {
        ASSERT_EQ(at(h, x, y), p.at(h, x, y));
        if (h == 0) {
          ASSERT_EQ(ok(h, x, y), p.allowed(h, x, y));
        }
        inside += ok(h, x, y) ? 1 : 0;
      }
  EXPECT_GT(inside, 100);
  // The free space reaches past every side: level 0 is allowed on the window's edge cells.
  EXPECT_TRUE(p.allowed(0, 0, p.height() / 2));
  EXPECT_TRUE(p.allowed(0, p.width() - 1, p.height() / 2));
  EXPECT_TRUE(p.allowed(0, p.width() / 2, 0));
  EXPECT_TRUE(p.allowed(0, p.width() / 2, p.height() - 1));
}

/// A copy reads its own tiles (a search's views point into the tiles): it outlives its
/// original, and the relocalizer gives the same answer on the copy, a moved pyramid and the
/// original.
TEST(ScorePyramid, ACopyAndAMoveReadTheSameValuesAndAnswers) {
  const Scene s;
  auto original = std::make_unique<ScorePyramid>(s.field.coarseScores(), 6, s.free, 0.5);
  const ScorePyramid copy(*original);
  ScorePyramid assigned_to;
  assigned_to = *original;
  const ScorePyramid& assigned = assigned_to;
  std::vector<Vec> scan;  // the first cluster's points seen from its centre, base frame
  for (std::size_t k = 0; k < 150; k += 2) scan.push_back(s.points[k] - Vec(-3.0, -2.0));
  RelocalizationWindow window;
  window.center = Pose2(-3.2, -1.9, 0.0);
  window.xy = 2.0;
  const RelocalizationResult want = relocalize(scan, *original, window, RelocalizerConfig());
  std::vector<std::uint8_t> values;
  for (int h = 0; h <= original->levels(); ++h)
    for (int y = 0; y < original->height(); y += 3)
      for (int x = 0; x < original->width(); x += 3) {
        values.push_back(original->at(h, x, y));
        values.push_back(original->allowed(h, x, y) ? 1 : 0);
      }
  const ScorePyramid moved(std::move(*original));
  original.reset();  // the copies must not read its (now freed) tiles
  std::vector<std::unique_ptr<std::uint8_t[]>> reuse;  // reuse the freed memory
  for (int k = 0; k < 200; ++k) reuse.emplace_back(new std::uint8_t[4096]()).get()[7] = 99;
  for (const ScorePyramid* p : {&copy, &assigned, &moved}) {
    std::size_t k = 0;
    for (int h = 0; h <= p->levels(); ++h)
      for (int y = 0; y < p->height(); y += 3)
        for (int x = 0; x < p->width(); x += 3) {
          ASSERT_EQ(p->at(h, x, y), values[k++]);
          ASSERT_EQ(p->allowed(h, x, y) ? 1 : 0, values[k++]);
        }
    const RelocalizationResult got = relocalize(scan, *p, window, RelocalizerConfig());
    EXPECT_EQ(got.nodes, want.nodes);
    EXPECT_EQ(got.score, want.score);
    EXPECT_EQ(got.pose.x, want.pose.x);
    EXPECT_EQ(got.pose.y, want.pose.y);
    EXPECT_EQ(got.pose.yaw, want.pose.yaw);
  }
  EXPECT_GT(want.nodes, 10);
  EXPECT_GT(want.score, 0.3);  // the scan matched something (the search did real work)
}

/// A search's allowed blocks (AllowedBlocks, built over its window on its lattice) are, block
/// for block, the OR of the allowed base over the block (allowed(h, ...)), at every level, for
/// lattices starting inside, left of and below the window, small and larger than the window.
TEST(ScorePyramid, AllowedBlocksAreTheBlocksOrOfTheAllowedBase) {
  const Scene s;
  const ScorePyramid p(s.field.coarseScores(), 6, s.free, 0.5);
  ASSERT_TRUE(p.hasAllowed());
  const auto brute = [&](int h, int x, int y) {  // the base's cells in the block, in the window
    for (int v = std::max(y, 0); v < std::min(y + (1 << h), p.height()); ++v)
      for (int u = std::max(x, 0); u < std::min(x + (1 << h), p.width()); ++u)
        if (p.allowed(0, u, v)) return true;
    return false;
  };
  int set = 0, clear = 0;
  struct Lattice {
    int ox, oy, extent;
  };
  for (const Lattice& l : {Lattice{10, 12, 60}, Lattice{-37, -5, 150}, Lattice{3, -70, 90},
                           Lattice{-100, -90, 2 * p.width() + 200}, Lattice{40, 30, 7}}) {
    const AllowedBlocks b = p.allowedBlocks(l.ox, l.oy, l.extent);
    for (int h = 1; h <= p.levels(); ++h) {
      const int n = l.extent >> h;
      for (int v = 0; v <= n; ++v)
        for (int u = 0; u <= n; ++u) {
          const int x = l.ox + (u << h), y = l.oy + (v << h);
          const bool want = brute(h, x, y);
          ASSERT_EQ(b.at(h, u, v), want) << l.ox << " " << l.oy << " " << h << " " << u << " " << v;
          // Where the corner is in the window, also the former pyramid's value.
          if (x >= 0 && y >= 0 && x < p.width() && y < p.height()) {
            ASSERT_EQ(p.allowed(h, x, y), want);
          }
          (want ? set : clear) += 1;
        }
    }
  }
  EXPECT_GT(set, 200);  // the test saw both answers
  EXPECT_GT(clear, 200);
  // Far smaller than the former whole-map levels 1..6 (~6 x a base level over the window).
  const AllowedBlocks whole = p.allowedBlocks(-64, -64, 2 * std::max(p.width(), p.height()) + 64);
  EXPECT_LT(whole.memoryBytes(), static_cast<std::size_t>(p.width()) * p.height() / 2);
  // Without the allowed pyramid: every block allowed, through ScorePyramid::allowed().
  const ScorePyramid plain(s.field.coarseScores(), 6);
  EXPECT_TRUE(plain.allowed(3, 5, 5));
}

}  // namespace
}  // namespace sparse_nav::core
