#include "sparse_nav/core/eval/map_vs_world.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace sparse_nav::core {
namespace {

/// A 4 x 4 m world of 0.1 m cells, all free but one wall column at x in [2.0, 2.1).
sim::OccupancyWorld worldWithOneWall() {
  sim::OccupancyWorld w;
  w.resolution = 0.1;
  w.origin_x = 0.0;
  w.origin_y = 0.0;
  w.width = 40;
  w.height = 40;
  w.occupied.assign(40 * 40, 0);
  for (int y = 0; y < 40; ++y) w.occupied[static_cast<std::size_t>(y) * 40 + 20] = 1;
  return w;
}

TEST(MapVsWorld, PointsOnTheWallScoreTheirDistanceAndOthersArePhantoms) {
  const sim::OccupancyWorld w = worldWithOneWall();
  // On the wall's cell centres (0 m), 0.1 m beside them, and one in the open (1 m away).
  const MapVsWorld r = compareMapToWorld({{2.05, 1.05}, {2.15, 2.05}, {1.0, 1.05}}, w);
  EXPECT_EQ(r.points, 3u);
  EXPECT_EQ(r.phantom, 1u);
  EXPECT_NEAR(r.rmse_m, std::sqrt(0.1 * 0.1 / 2.0), 1e-9);
}

TEST(MapVsWorld, TheGridsBorderIsAWallAsInTheSimulator) {
  // The simulator's laser returns at the grid's edge where the world has an opening, so map
  // points there are on a wall, not where no wall is.
  const sim::OccupancyWorld w = worldWithOneWall();
  const MapVsWorld r = compareMapToWorld({{0.02, 1.0}, {3.98, 3.0}, {1.0, 3.97}}, w);
  EXPECT_EQ(r.phantom, 0u);
  EXPECT_LT(r.rmse_m, 0.1);
}

}  // namespace
}  // namespace sparse_nav::core
