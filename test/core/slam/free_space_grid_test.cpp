#include "sparse_nav/core/slam/free_space_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace sparse_nav::core {
namespace {

constexpr double kRes = 0.1;

/// Centre of global cell (gx, gy).
Eigen::Vector2d centre(int gx, int gy) { return {(gx + 0.5) * kRes, (gy + 0.5) * kRes}; }

/// Distance from p to segment [a, b].
double segmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

TEST(FreeSpaceGrid, AxisAndDiagonalRaysAreExact) {
  FreeSpaceGrid grid;
  const Eigen::Vector2d o = centre(0, 0);
  // +x 20 cells, -y 15 cells, +x+y diagonal 10 cells.
  grid.addScan(o, {centre(20, 0), centre(0, -15), centre(10, 10)});
  for (int x = 0; x < 20; ++x) EXPECT_GT(grid.freeCount(centre(x, 0)), 0) << x;
  EXPECT_EQ(grid.freeCount(centre(20, 0)), 0);  // the end (obstacle) cell
  for (int x = 21; x < 30; ++x) EXPECT_EQ(grid.freeCount(centre(x, 0)), 0) << x;  // behind
  for (int y = 0; y > -15; --y) EXPECT_GT(grid.freeCount(centre(0, y)), 0) << y;
  EXPECT_EQ(grid.freeCount(centre(0, -15)), 0);
  EXPECT_EQ(grid.freeCount(centre(0, -16)), 0);
  for (int k = 0; k < 10; ++k) EXPECT_GT(grid.freeCount(centre(k, k)), 0) << k;
  EXPECT_EQ(grid.freeCount(centre(10, 10)), 0);
  EXPECT_EQ(grid.freeCount(centre(11, 11)), 0);
  // Off-ray cells untouched; the origin cell is crossed by all three rays.
  EXPECT_EQ(grid.freeCount(centre(5, 3)), 0);
  EXPECT_EQ(grid.freeCount(centre(-1, 0)), 0);
  EXPECT_EQ(grid.freeCount(centre(0, 0)), 3);
  EXPECT_EQ(grid.freeCount(centre(1, 0)), 1);
  EXPECT_TRUE(grid.isObservedFree(centre(3, 0)));
  EXPECT_FALSE(grid.isObservedFree(centre(3, 1)));
}

TEST(FreeSpaceGrid, FanOfRaysMarksTheRaysOnly) {
  FreeSpaceGrid grid;
  const Eigen::Vector2d o(0.53, -0.27);
  const int n = 36;
  const double len = 2.0;
  std::vector<Eigen::Vector2d> ends;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n + 0.013;
    ends.push_back(o + len * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  grid.addScan(o, ends);
  EXPECT_EQ(grid.freeCount(o), n);  // every ray leaves the origin cell

  const auto& g = grid.grid();
  int marked = 0;
  for (int ly = 0; ly < g.height(); ++ly) {
    for (int lx = 0; lx < g.width(); ++lx) {
      if (g.at(lx, ly) == 0) continue;
      ++marked;
      const Eigen::Vector2d c = centre(g.minX() + lx, g.minY() + ly);
      double best = std::numeric_limits<double>::infinity();
      for (const auto& e : ends) best = std::min(best, segmentDistance(c, o, e));
      // A marked cell lies on some ray (within a cell diagonal: Bresenham).
      EXPECT_LE(best, std::sqrt(2.0) * kRes) << "cell " << c.transpose() << " is on no ray";
      // ... and no farther from the origin than the ray length.
      EXPECT_LE((c - o).norm(), len + std::sqrt(0.5) * kRes);
    }
  }
  EXPECT_GT(marked, n * 10);
  for (const auto& e : ends) {
    const Eigen::Vector2d dir = (e - o).normalized();
    // Along the ray, every sample has a marked cell within one cell (Chebyshev) ...
    for (double t = 0.0; t < len - 2 * kRes; t += 0.25 * kRes) {
      const Eigen::Vector2d p = o + t * dir;
      bool near = false;
      for (int dx = -1; dx <= 1 && !near; ++dx)
        for (int dy = -1; dy <= 1 && !near; ++dy)
          near = grid.freeCount(p + kRes * Eigen::Vector2d(dx, dy)) > 0;
      EXPECT_TRUE(near) << "sample " << p.transpose() << " of ray to " << e.transpose();
    }
    // ... the sample at the middle is itself marked far from the crowded origin in most
    // cases (checked in aggregate below), the end cell is not, and behind it nothing is.
    EXPECT_EQ(grid.freeCount(e), 0) << "end cell " << e.transpose();
    for (double t = len + 2 * kRes; t < len + 1.0; t += 0.5 * kRes)
      EXPECT_EQ(grid.freeCount(o + t * dir), 0) << "behind the end of the ray to " << e.transpose();
  }
  // Most samples along the rays fall in a marked cell exactly.
  int on = 0, total = 0;
  for (const auto& e : ends) {
    const Eigen::Vector2d dir = (e - o).normalized();
    for (double t = 0.3; t < len - 0.3; t += 0.05, ++total) on += grid.freeCount(o + t * dir) > 0;
  }
  EXPECT_GT(on, 0.7 * total);
}

TEST(FreeSpaceGrid, MaxRayLengthCutsRays) {
  FreeSpaceGrid::Config cfg;
  cfg.max_ray_length = 1.0;
  FreeSpaceGrid grid(cfg);
  const Eigen::Vector2d o = centre(0, 0);
  grid.addScan(o, {centre(40, 0), centre(0, 40)});
  for (int x = 0; x < 10; ++x) EXPECT_GT(grid.freeCount(centre(x, 0)), 0) << x;
  for (int x = 10; x < 45; ++x) EXPECT_EQ(grid.freeCount(centre(x, 0)), 0) << x;
  for (int y = 0; y < 10; ++y) EXPECT_GT(grid.freeCount(centre(0, y)), 0) << y;
  for (int y = 10; y < 45; ++y) EXPECT_EQ(grid.freeCount(centre(0, y)), 0) << y;
  // The window did not grow to hold the far (cut) end points.
  EXPECT_LT(grid.grid().minX() + grid.grid().width(), 40 + 64);

  // Non-finite ends are skipped, not cast.
  FreeSpaceGrid g2;
  g2.addScan(o, {Eigen::Vector2d(std::numeric_limits<double>::quiet_NaN(), 0.0),
                 Eigen::Vector2d(std::numeric_limits<double>::infinity(), 1.0), centre(5, 0)});
  EXPECT_EQ(g2.freeCount(o), 1);
  EXPECT_GT(g2.freeCount(centre(4, 0)), 0);
}

TEST(FreeSpaceGrid, CountsSaturateAt255) {
  FreeSpaceGrid grid;
  for (int i = 0; i < 300; ++i) grid.addScan(centre(0, 0), {centre(3, 0)});
  EXPECT_EQ(grid.freeCount(centre(1, 0)), 255);
}

FreeSpaceGrid sampleGrid() {
  FreeSpaceGrid grid;
  std::vector<Eigen::Vector2d> ends;
  for (int i = 0; i < 90; ++i) {
    const double a = 2.0 * M_PI * i / 90;
    ends.push_back(Eigen::Vector2d(-3.1, 2.2) +
                   (1.0 + 0.03 * i) * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  grid.addScan({-3.1, 2.2}, ends);
  grid.addScan({4.0, -5.0}, {Eigen::Vector2d(6.0, -7.5), Eigen::Vector2d(2.0, -5.0)});
  return grid;
}

TEST(FreeSpaceGrid, SnapshotRoundTripIsExact) {
  const FreeSpaceGrid grid = sampleGrid();
  MapSnapshot s;
  grid.toSnapshot(s);
  EXPECT_DOUBLE_EQ(s.free_resolution, kRes);
  ASSERT_EQ(s.free_cells.size(), static_cast<std::size_t>(s.free_width) * s.free_height);
  ASSERT_GT(s.free_cells.size(), 0u);

  FreeSpaceGrid::Config other;
  other.resolution = 0.25;  // replaced by the snapshot's
  FreeSpaceGrid loaded(other);
  loaded.fromSnapshot(s);
  EXPECT_DOUBLE_EQ(loaded.config().resolution, kRes);
  MapSnapshot s2;
  loaded.toSnapshot(s2);
  EXPECT_EQ(s2.free_resolution, s.free_resolution);
  EXPECT_EQ(s2.free_origin_x, s.free_origin_x);
  EXPECT_EQ(s2.free_origin_y, s.free_origin_y);
  EXPECT_EQ(s2.free_width, s.free_width);
  EXPECT_EQ(s2.free_height, s.free_height);
  EXPECT_EQ(s2.free_cells, s.free_cells);
  EXPECT_EQ(loaded.grid().minX(), grid.grid().minX());
  EXPECT_EQ(loaded.grid().minY(), grid.grid().minY());
  // Same answers at world coordinates.
  for (double y = -8.0; y < 5.0; y += 0.037)
    for (double x = -6.0; x < 8.0; x += 0.041)
      ASSERT_EQ(loaded.freeCount({x, y}), grid.freeCount({x, y})) << x << " " << y;
  // The loaded grid keeps working: a new scan grows it.
  loaded.addScan({20.0, 20.0}, {Eigen::Vector2d(21.0, 20.0)});
  EXPECT_GT(loaded.freeCount({20.5, 20.05}), 0);
  EXPECT_EQ(loaded.freeCount({-3.1, 2.2}), grid.freeCount({-3.1, 2.2}));

  // An empty grid round-trips too.
  FreeSpaceGrid empty;
  MapSnapshot se;
  empty.toSnapshot(se);
  EXPECT_EQ(se.free_width * se.free_height, 0u);
  FreeSpaceGrid loaded_empty;
  EXPECT_NO_THROW(loaded_empty.fromSnapshot(se));
  EXPECT_EQ(loaded_empty.freeCount({0, 0}), 0);
}

TEST(FreeSpaceGrid, FromSnapshotRefusesInconsistentSnapshot) {
  const FreeSpaceGrid grid = sampleGrid();
  MapSnapshot good;
  grid.toSnapshot(good);
  {
    MapSnapshot s = good;
    s.free_cells.pop_back();
    FreeSpaceGrid g;
    EXPECT_THROW(g.fromSnapshot(s), std::invalid_argument);
  }
  {
    MapSnapshot s = good;
    s.free_width += 1;
    FreeSpaceGrid g;
    EXPECT_THROW(g.fromSnapshot(s), std::invalid_argument);
  }
  for (const double bad : {0.0, -0.1, std::numeric_limits<double>::quiet_NaN()}) {
    MapSnapshot s = good;
    s.free_resolution = bad;
    FreeSpaceGrid g;
    EXPECT_THROW(g.fromSnapshot(s), std::invalid_argument) << bad;
  }
  // A refused snapshot leaves the grid as it was.
  FreeSpaceGrid g = sampleGrid();
  MapSnapshot s = good;
  s.free_height = 0;
  EXPECT_THROW(g.fromSnapshot(s), std::invalid_argument);
  EXPECT_EQ(g.freeCount({-3.1, 2.2}), grid.freeCount({-3.1, 2.2}));
}

TEST(FreeSpaceGrid, ConfigValidation) {
  FreeSpaceGrid::Config c;
  EXPECT_TRUE(c.validate().empty());
  c.resolution = 0.0;
  EXPECT_NE(c.validate().find("resolution"), std::string::npos);
  c = {};
  c.max_ray_length = std::numeric_limits<double>::infinity();
  EXPECT_NE(c.validate().find("max_ray_length"), std::string::npos);
  c = {};
  c.max_ray_length = -1.0;
  EXPECT_NE(c.validate().find("max_ray_length"), std::string::npos);
}

}  // namespace
}  // namespace sparse_nav::core
