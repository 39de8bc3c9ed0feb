#include "sparse_nav/core/slam/occupancy_render.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace sparse_nav::core {
namespace {

void addPoint(SparsePointMap2& map, double x, double y) {
  map.insertUnchecked(Eigen::Vector2d(x, y), Eigen::Vector2d(x, y), Eigen::Vector2d::Zero(), 0);
}

/// Value of the cell containing world point (x, y).
std::int8_t cellAt(const OccupancyGridData& g, double x, double y) {
  const int cx = static_cast<int>(std::floor((x - g.origin_x) / g.resolution));
  const int cy = static_cast<int>(std::floor((y - g.origin_y) / g.resolution));
  EXPECT_TRUE(cx >= 0 && cy >= 0 && cx < g.width && cy < g.height) << x << ", " << y;
  if (!(cx >= 0 && cy >= 0 && cx < g.width && cy < g.height)) return -2;
  return g.at(cx, cy);
}

TEST(OccupancyRender, EmptyMapGivesEmptyGrid) {
  const OccupancyGridData g = renderOccupancy(SparsePointMap2(), FreeSpaceGrid(), 0.05);
  EXPECT_EQ(g.width, 0);
  EXPECT_EQ(g.height, 0);
  EXPECT_TRUE(g.cells.empty());
}

TEST(OccupancyRender, SinglePointIsOccupiedWithUnknownBorder) {
  SparsePointMap2 map;
  addPoint(map, 1.02, -0.33);
  const OccupancyGridData g = renderOccupancy(map, FreeSpaceGrid(), 0.05);
  ASSERT_EQ(g.width, 3);
  ASSERT_EQ(g.height, 3);
  EXPECT_DOUBLE_EQ(g.resolution, 0.05);
  // Cell of the point is [1.0, 1.05) x [-0.35, -0.30); the border adds one cell each side.
  EXPECT_NEAR(g.origin_x, 0.95, 1e-12);
  EXPECT_NEAR(g.origin_y, -0.40, 1e-12);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x)
      EXPECT_EQ(g.at(x, y), (x == 1 && y == 1) ? kOccupancyOccupied : kOccupancyUnknown);
}

TEST(OccupancyRender, RowZeroIsTheLowestY) {
  SparsePointMap2 map;
  addPoint(map, 0.01, 0.01);
  addPoint(map, 0.01, 1.01);
  const OccupancyGridData g = renderOccupancy(map, FreeSpaceGrid(), 0.1);
  ASSERT_EQ(g.height, 13);
  EXPECT_EQ(g.at(1, 1), kOccupancyOccupied);
  EXPECT_EQ(g.at(1, 11), kOccupancyOccupied);
  EXPECT_EQ(g.at(1, 6), kOccupancyUnknown);
}

TEST(OccupancyRender, RayCastFreeSpaceAndWallPoints) {
  // A robot at the origin sees a wall at x = 2 (y from -1 to 1); rays end on the wall points.
  SparsePointMap2 map;
  FreeSpaceGrid free;  // 0.1 m cells
  std::vector<Eigen::Vector2d> ends;
  // Coordinates off the cell boundaries, so the expectations do not hinge on rounding.
  for (int i = 0; i < 20; ++i) {
    const double y = -0.98 + 0.1 * i;
    addPoint(map, 2.02, y);
    ends.emplace_back(2.02, y);
  }
  free.addScan(Eigen::Vector2d(0.0, 0.0), ends);

  const OccupancyGridData g = renderOccupancy(map, free, 0.05);
  ASSERT_GT(g.width, 0);
  ASSERT_EQ(g.cells.size(), static_cast<std::size_t>(g.width) * g.height);
  // The origin on a multiple of the resolution, so renders of a growing map line up.
  EXPECT_NEAR(std::remainder(g.origin_x, 0.05), 0.0, 1e-9);
  EXPECT_NEAR(std::remainder(g.origin_y, 0.05), 0.0, 1e-9);

  EXPECT_EQ(cellAt(g, 0.02, 0.02), kOccupancyFree);  // the robot's own cell
  EXPECT_EQ(cellAt(g, 1.0, 0.02), kOccupancyFree);   // on the ray straight ahead
  EXPECT_EQ(cellAt(g, 1.5, 0.5), kOccupancyFree);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(cellAt(g, 2.02, -0.98 + 0.1 * i), kOccupancyOccupied) << i;
  EXPECT_EQ(cellAt(g, 2.07, 0.02), kOccupancyUnknown);  // the border behind the wall
  EXPECT_EQ(cellAt(g, 0.1, 0.9), kOccupancyUnknown);    // beside the robot, never seen

  // Extent: the observed free cells and the points plus one cell, not the free grid's padding.
  EXPECT_GE(g.origin_x, -0.2);
  EXPECT_LE(g.origin_x + g.width * g.resolution, 2.15 + 1e-9);
  EXPECT_LE(g.width * g.resolution, 2.5);
  EXPECT_LE(g.height * g.resolution, 2.5);
  EXPECT_GT(free.grid().width(), g.width / 2);  // the free grid's window is larger indeed
}

TEST(OccupancyRender, OccupiedWinsOverFree) {
  SparsePointMap2 map;
  FreeSpaceGrid free;
  free.addScan(Eigen::Vector2d(0.05, 0.05), {Eigen::Vector2d(3.05, 0.05)});
  addPoint(map, 1.52, 0.07);  // a point in the middle of the observed-free ray
  const OccupancyGridData g = renderOccupancy(map, free, 0.05);
  EXPECT_EQ(cellAt(g, 1.52, 0.07), kOccupancyOccupied);
  EXPECT_EQ(cellAt(g, 1.43, 0.07), kOccupancyFree);
  EXPECT_EQ(cellAt(g, 1.62, 0.07), kOccupancyFree);
}

TEST(OccupancyRender, ExtentCoversPointsOutsideTheFreeSpace) {
  SparsePointMap2 map;
  FreeSpaceGrid free;
  free.addScan(Eigen::Vector2d(0.0, 0.0), {Eigen::Vector2d(1.0, 0.0)});
  addPoint(map, -5.03, 7.03);
  const OccupancyGridData g = renderOccupancy(map, free, 0.1);
  EXPECT_EQ(cellAt(g, -5.03, 7.03), kOccupancyOccupied);
  EXPECT_EQ(cellAt(g, 0.5, 0.05), kOccupancyFree);
  EXPECT_LE(g.origin_x, -5.13);
  EXPECT_GE(g.origin_y + g.height * g.resolution, 7.13);
}

TEST(OccupancyRender, RejectsBadResolution) {
  SparsePointMap2 map;
  addPoint(map, 0.0, 0.0);
  EXPECT_THROW(renderOccupancy(map, FreeSpaceGrid(), 0.0), std::invalid_argument);
  EXPECT_THROW(renderOccupancy(map, FreeSpaceGrid(), -0.1), std::invalid_argument);
  EXPECT_THROW(renderOccupancy(map, FreeSpaceGrid(), std::nan("")), std::invalid_argument);
}

TEST(OccupancyRender, RefusesAbsurdExtent) {
  SparsePointMap2 map;
  addPoint(map, 0.0, 0.0);
  addPoint(map, 1e4, 1e4);  // 10 km square at 1 mm
  EXPECT_THROW(renderOccupancy(map, FreeSpaceGrid(), 0.001), std::invalid_argument);
}

/// The dense render as renderOccupancy did it before the row renderer, cell for cell: the free
/// pass over the whole grid, then every map point's cell occupied.
std::vector<std::int8_t> denseReference(const SparsePointMap2& map, const FreeSpaceGrid& free,
                                        const OccupancyGridData& g) {
  std::vector<std::int8_t> cells(static_cast<std::size_t>(g.width) * g.height, kOccupancyUnknown);
  const long long x0 = std::llround(g.origin_x / g.resolution);
  const long long y0 = std::llround(g.origin_y / g.resolution);
  if (!free.grid().empty())
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        const Eigen::Vector2d c((static_cast<double>(x0 + x) + 0.5) * g.resolution,
                                (static_cast<double>(y0 + y) + 0.5) * g.resolution);
        if (free.freeCount(c) > 0)
          cells[static_cast<std::size_t>(y) * g.width + x] = kOccupancyFree;
      }
  for (const auto& p : map.points()) {
    if (!p.position.allFinite()) continue;
    const long long x = static_cast<long long>(std::floor(p.position.x() / g.resolution)) - x0;
    const long long y = static_cast<long long>(std::floor(p.position.y() / g.resolution)) - y0;
    cells[static_cast<std::size_t>(y * g.width + x)] = kOccupancyOccupied;
  }
  return cells;
}

TEST(OccupancyRender, RowsEqualTheDenseRender) {
  // Random rays and points (several in one cell, one non-finite), at two resolutions.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  SparsePointMap2 map;
  FreeSpaceGrid free;
  for (int k = 0; k < 40; ++k) {
    const Eigen::Vector2d origin(u(rng), u(rng));
    std::vector<Eigen::Vector2d> ends;
    for (int i = 0; i < 30; ++i) {
      ends.emplace_back(u(rng) * 1.5, u(rng) * 1.5);
      addPoint(map, ends.back().x(), ends.back().y());
    }
    free.addScan(origin, ends);
  }
  addPoint(map, 0.501, 0.502);
  addPoint(map, 0.502, 0.501);
  addPoint(map, std::nan(""), 1.0);
  for (const double res : {0.05, 0.13}) {
    const OccupancyGridData g = renderOccupancy(map, free, res);
    ASSERT_GT(g.width, 100 * 0.05 / res);
    EXPECT_EQ(g.cells, denseReference(map, free, g)) << res;
    const OccupancyRowRenderer rows(map, free, res);
    ASSERT_EQ(rows.width(), g.width);
    ASSERT_EQ(rows.height(), g.height);
    EXPECT_EQ(rows.originX(), g.origin_x);
    EXPECT_EQ(rows.originY(), g.origin_y);
    std::vector<std::int8_t> row(static_cast<std::size_t>(g.width));
    for (int y = 0; y < g.height; y += 7) {
      rows.renderRow(y, row.data());
      ASSERT_TRUE(
          std::equal(row.begin(), row.end(), g.cells.begin() + static_cast<long>(y) * g.width))
          << y;
    }
  }
}

}  // namespace
}  // namespace sparse_nav::core
